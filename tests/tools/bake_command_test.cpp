// `radbake bake` end to end: the files it writes and how it refuses bad options.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "radiosity/bake.h"
#include "scratch.h"

namespace radbake::tools {
namespace {

namespace fs = std::filesystem;

struct CommandRun {
    int exit_code;
    std::string output;  ///< stdout and stderr
};

CommandRun radbake(const std::string& arguments) {
    const std::string command = std::string(RADBAKE_BINARY) + " " + arguments + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    CommandRun run{-1, {}};
    if (!pipe) return run;
    char buffer[4096];
    while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe))
        run.output.append(buffer, n);
    const int status = pclose(pipe);
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return run;
}

const std::string k_scene = RADBAKE_DATA_DIR "/cornell-box/scene.json";

fs::path scratch(const std::string& name) {
    const fs::path dir = radbake_test::scratch_dir() / name;
    fs::remove_all(dir);
    fs::create_directories(dir.parent_path());
    return dir;
}

TEST(BakeCommand, WritesEveryFileAndASummary) {
    const fs::path out = scratch("cornell");
    const CommandRun run = radbake("bake " + k_scene + " -o " + out.string() +
                                   " --patches 800 --rays-per-patch 64 --solver jacobi --seed 7");
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_NE(run.output.find("baked"), std::string::npos) << run.output;
    for (const char* f : {"radiosity.vtp", "baked.ply", "baked.glb", "bake.json", "bake.bin"}) {
        EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
    }
    const radiosity::Bake bake = radiosity::read_bake(out);
    EXPECT_NEAR(double(bake.patches.patches.size()), 800.0, 8.0);
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName((out / "radiosity.vtp").c_str());
    reader->Update();
    ASSERT_EQ(reader->GetErrorCode(), 0u);
    EXPECT_EQ(reader->GetOutput()->GetNumberOfCells(), vtkIdType(bake.patches.patches.size()));
    for (const char* name : {"radiosity", "radiosity_back", "radiance", "emission", "reflectance",
                             "area", "patch_id", "material"}) {
        EXPECT_NE(reader->GetOutput()->GetCellData()->GetArray(name), nullptr) << name;
    }
    EXPECT_NE(reader->GetOutput()->GetPointData()->GetArray("radiance"), nullptr);

    // --quiet prints nothing on success; --patch-size sets the longest edge.
    const fs::path sized = scratch("sized");
    const CommandRun quiet = radbake("--quiet bake " + k_scene + " -o " + sized.string() +
                                     " --patch-size 80 --rays-per-patch 16");
    ASSERT_EQ(quiet.exit_code, 0) << quiet.output;
    EXPECT_TRUE(quiet.output.empty()) << quiet.output;
    EXPECT_LE(radiosity::read_bake(sized).patches.max_edge, 80.0f);
}

std::string bake_method(const fs::path& out) {
    std::ifstream in(out / "bake.json");
    return nlohmann::json::parse(in).at("method").get<std::string>();
}

// Two diffuse unit squares, a lamp facing a floor one unit below it: a scene whose default bakes
// take a fraction of a second, for tests of options rather than of the bake. `extra_material`
// ("name": {...}) is added to its materials, used by no surface. Written into the running
// test's own folder: ctest runs the tests that use it in parallel.
std::string two_squares_scene(const std::string& extra_material = "") {
    const fs::path scene = radbake_test::scratch_dir() / "two-squares" / "scene.json";
    fs::remove_all(scene.parent_path());
    fs::create_directories(scene.parent_path());
    fs::copy_file(RADBAKE_DATA_DIR "/scenes/unit-quad.obj", scene.parent_path() / "unit-quad.obj");
    std::ofstream(scene) << R"({
  "camera": {"position": [0, 0.5, 3], "look_at": [0, 0.5, 0], "up": [0, 1, 0], "fov_y": 60,
             "width": 16, "height": 16},
  "materials": {
    "lamp": {"type": "diffuse", "reflectance": 0.5, "emission": 1},
    "grey": {"type": "diffuse", "reflectance": 0.5})"
                         << (extra_material.empty() ? "" : ",\n    " + extra_material) << R"(
  },
  "objects": [
    {"mesh": "unit-quad.obj", "material": "grey",
     "transform": {"rotate": {"axis": [1, 0, 0], "degrees": -90}}},
    {"mesh": "unit-quad.obj", "material": "lamp",
     "transform": {"rotate": {"axis": [1, 0, 0], "degrees": 90}, "translate": [0, 1, 0]}}
  ]
})";
    return scene.string();
}

// Without --method the scene chooses (hierarchical for a diffuse scene); an option of one
// method chooses that method; options of both are refused.
TEST(BakeCommand, MethodAutoFollowsTheSceneUnlessAnOptionChooses) {
    const std::string scene = two_squares_scene();
    const fs::path out = scratch("auto");
    ASSERT_EQ(radbake("--quiet bake " + scene + " -o " + out.string()).exit_code, 0);
    EXPECT_EQ(bake_method(out), "hierarchical");
    ASSERT_EQ(radbake("--quiet bake " + scene + " -o " + out.string() + " --patches 300").exit_code,
              0);
    EXPECT_EQ(bake_method(out), "flat");
    ASSERT_EQ(radbake("--quiet bake " + scene + " -o " + out.string() + " --checkpoint-interval 5")
                  .exit_code,
              0);
    EXPECT_EQ(bake_method(out), "flat");
    ASSERT_EQ(radbake("--quiet bake " + scene + " -o " + out.string() + " --error 0.8").exit_code,
              0);
    EXPECT_EQ(bake_method(out), "hierarchical");
    // The final gather's light samples: a hierarchical option, reported in bake.json.
    ASSERT_EQ(radbake("--quiet bake " + scene + " -o " + out.string() +
                      " --gather-light-samples 16 --gather-rays 64")
                  .exit_code,
              0);
    EXPECT_EQ(bake_method(out), "hierarchical");
    {
        std::ifstream in(out / "bake.json");
        const nlohmann::json gather = nlohmann::json::parse(in).at("hierarchy").at("final_gather");
        EXPECT_EQ(gather.at("light_samples_per_vertex_side").get<int>(), 16);
        EXPECT_EQ(gather.at("rays_per_vertex_side").get<int>(), 64);
    }
    for (const std::string bad : {"--gather-light-samples -1", "--gather-light-samples 70000"}) {
        const CommandRun run = radbake("bake " + scene + " -o " + out.string() + " " + bad);
        EXPECT_EQ(run.exit_code, 2) << bad << ": " << run.output;
        EXPECT_NE(run.output.find("--gather-light-samples"), std::string::npos) << run.output;
    }
    const CommandRun both =
        radbake("bake " + scene + " -o " + out.string() + " --patches 300 --error 0.8");
    EXPECT_EQ(both.exit_code, 2) << both.output;
    EXPECT_NE(both.output.find("--error"), std::string::npos) << both.output;
}

// --method hierarchical warns that mirrors and glass only occlude, when the scene has such a
// surface: a mirror material that no surface uses is no reason.
TEST(BakeCommand, HierarchicalWarnsOfMirrorSurfacesNotOfUnusedMirrorMaterials) {
    const fs::path out = scratch("mirror-warning");
    const std::string warning = "treats mirrors and glass as occluders only";
    // Coarse bakes: the warning is given before the bake, whatever its settings.
    const std::string coarse = " --error 1 --gather-rays 16 --gather-light-samples 16";
    const CommandRun mirror = radbake("--quiet bake " RADBAKE_DATA_DIR
                                      "/scenes/cornell-mirror.json --method hierarchical -o " +
                                      out.string() + coarse);
    ASSERT_EQ(mirror.exit_code, 0) << mirror.output;
    EXPECT_NE(mirror.output.find(warning), std::string::npos) << mirror.output;

    const std::string scene =
        two_squares_scene(R"("chrome": {"type": "mirror", "reflectance": 0.9})");
    const CommandRun unused =
        radbake("--quiet bake " + scene + " --method hierarchical -o " + out.string() + coarse);
    ASSERT_EQ(unused.exit_code, 0) << unused.output;
    EXPECT_EQ(unused.output.find(warning), std::string::npos) << unused.output;
}

TEST(BakeCommand, BadOptionsExitTwoWithAMessageNamingThem) {
    const fs::path out = scratch("bad");
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--patch-size -5", "--patch-size"},
        {"--patch-size 0", "--patch-size"},
        {"--patches 0", "--patches"},
        {"--rays-per-patch 0", "--rays-per-patch"},
        {"--solver conjugate", "solver"},
        {"--tolerance 0", "--tolerance"},
        {"--crease-angle 270", "--crease-angle"},
        {"--specular-paths maybe", "--specular-paths"},
        {"--patch-size 10 --patches 100", "patch"},
    };
    for (const auto& [options, mention] : cases) {
        const CommandRun run = radbake("bake " + k_scene + " -o " + out.string() + " " + options);
        EXPECT_EQ(run.exit_code, 2) << options << ": " << run.output;
        EXPECT_NE(run.output.find(mention), std::string::npos) << options << ": " << run.output;
        EXPECT_FALSE(fs::exists(out / "bake.bin")) << options;
    }
    const CommandRun missing =
        radbake("bake " + out.string() + "/no-such-scene.json -o " + out.string());
    EXPECT_EQ(missing.exit_code, 2) << missing.output;
    EXPECT_NE(missing.output.find("no-such-scene.json"), std::string::npos) << missing.output;
}

TEST(BakeCommand, BakeFileIsTheSameBytesForOneAndTwoThreads) {
    std::vector<std::string> bytes;
    for (const int threads : {1, 2}) {
        const fs::path out = scratch("threads-" + std::to_string(threads));
        const CommandRun run =
            radbake("--quiet --threads " + std::to_string(threads) + " bake " + k_scene + " -o " +
                    out.string() + " --patches 700 --rays-per-patch 32");
        ASSERT_EQ(run.exit_code, 0) << run.output;
        std::ifstream in(out / "bake.bin", std::ios::binary);
        bytes.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    EXPECT_FALSE(bytes[0].empty());
    EXPECT_TRUE(bytes[0] == bytes[1]);
}

TEST(BakeCommand, PlotsTheResidualHistory) {
    // VTK charts render through X11 (DEPS.md pitfall 4); the suite runs under xvfb-run.
    if (!std::getenv("DISPLAY")) GTEST_SKIP() << "needs an X display (run under xvfb-run -a)";
    const fs::path out = scratch("plot");
    fs::create_directories(out);
    const fs::path png = out / "residual.png";
    const CommandRun run = radbake("bake " + k_scene + " -o " + out.string() +
                                   " --patches 300 --rays-per-patch 16 --plot " + png.string());
    ASSERT_EQ(run.exit_code, 0) << run.output;
    std::ifstream in(png, std::ios::binary);
    char magic[8] = {};
    in.read(magic, sizeof magic);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
    EXPECT_GT(fs::file_size(png), 2000u);
    EXPECT_GT(fs::file_size(out / "residual-time.png"), 2000u);  // against solver time
    // A plot into a missing folder is refused before any work.
    const CommandRun bad = radbake("bake " + k_scene + " -o " + out.string() + " --plot " +
                                   (out / "no" / "such.png").string());
    EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

}  // namespace
}  // namespace radbake::tools
