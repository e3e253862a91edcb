// `radbake render` end to end: runs the real binary (tests/cli.h) on scenes written here.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "cli.h"
#include "mesh/image.h"

namespace radbake {
namespace {

namespace fs = std::filesystem;

fs::path dir() {
    const fs::path d = radbake_test::scratch_dir() / "cli";
    fs::create_directories(d);
    return d;
}

fs::path write_file(const std::string& name, const std::string& text) {
    const fs::path p = dir() / name;
    std::ofstream(p) << text;
    return p;
}

std::string file_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// A floor, a lamp facing down and a mirror sphere.
const char* k_box_obj =
    "mtllib box.mtl\n"
    "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\n"
    "v -0.3 1 -0.3\nv 0.3 1 -0.3\nv 0.3 1 0.3\nv -0.3 1 0.3\n"
    "usemtl floor\nf 1 4 3 2\n"
    "usemtl lamp\nf 5 6 7 8\n";
const char* k_box_mtl =
    "newmtl floor\nKd 0.6 0.6 0.6\n"
    "newmtl lamp\nKd 0.5 0.5 0.5\nKe 10 10 10\n";

std::string scene_json(const std::string& sphere_radius = "0.2",
                       const std::string& sphere_material = "chrome") {
    return "{\n"
           "  \"camera\": {\"position\": [0, 0.5, 3], \"look_at\": [0, 0.4, 0], \"up\": [0, 1, "
           "0],\n"
           "             \"fov_y\": 45, \"width\": 24, \"height\": 16},\n"
           "  \"materials\": {\"chrome\": {\"type\": \"mirror\", \"reflectance\": [0.9, 0.9, "
           "0.9]}},\n"
           "  \"objects\": [\n"
           "    {\"mesh\": \"box.obj\"},\n"
           "    {\"sphere\": {\"center\": [0, 0.2, 0], \"radius\": " +
           sphere_radius +
           "},\n"
           "     \"material\": \"" +
           sphere_material +
           "\"}\n"
           "  ]\n"
           "}\n";
}

fs::path good_scene() {
    write_file("box.obj", k_box_obj);
    write_file("box.mtl", k_box_mtl);
    return write_file("scene.json", scene_json());
}

TEST(RenderCli, RendersExrAndPngAndPrintsASummary) {
    const fs::path scene = good_scene();
    const fs::path exr = dir() / "good.exr", png = dir() / "good.png";
    fs::remove(exr);
    fs::remove(png);
    const auto r =
        radbake_test::run_radbake("render " + scene.string() + " --integrator path --spp 8 -o " +
                                  exr.string() + " --png " + png.string() + " --exposure 1");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("samples/s"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("rays/s"), std::string::npos) << r.out;
    const radbake::Image image = radbake::read_exr(exr);
    EXPECT_EQ(image.width, 24);
    EXPECT_EQ(image.height, 16);
    EXPECT_TRUE(fs::exists(png));
    const auto quiet = radbake_test::run_radbake(
        "--quiet render " + scene.string() + " --spp 2 --width 8 --height 4 -o " + exr.string());
    ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
    EXPECT_EQ(quiet.out, "");
    EXPECT_EQ(quiet.err, "");
    EXPECT_EQ(radbake::read_exr(exr).width, 8);
    // A bare model renders too, with the camera the loader frames it with.
    const auto model = radbake_test::run_radbake("--quiet render " + (dir() / "box.obj").string() +
                                                 " --spp 2 -o " + exr.string());
    ASSERT_EQ(model.exit_code, 0) << model.err;
}

TEST(RenderCli, OneAndTwoThreadsWriteTheSameBytes) {
    const fs::path scene = good_scene();
    const fs::path a = dir() / "t1.exr", b = dir() / "t2.exr";
    ASSERT_EQ(radbake_test::run_radbake("--quiet --threads 1 render " + scene.string() +
                                        " --spp 16 --seed 3 -o " + a.string())
                  .exit_code,
              0);
    ASSERT_EQ(radbake_test::run_radbake("--quiet --threads 2 render " + scene.string() +
                                        " --spp 16 --seed 3 -o " + b.string())
                  .exit_code,
              0);
    EXPECT_EQ(file_bytes(a), file_bytes(b));
}

// Runs a render that must fail with exit code 2, a message containing `needle`, and no output.
void expect_input_error(const std::string& arguments, const std::string& needle) {
    const fs::path out = dir() / "must_not_exist.exr";
    fs::remove(out);
    const auto r = radbake_test::run_radbake("render " + arguments + " -o " + out.string());
    EXPECT_EQ(r.exit_code, 2) << arguments << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << arguments << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << arguments;
    // No temporary left behind either.
    for (const auto& entry : fs::directory_iterator(dir())) {
        EXPECT_EQ(entry.path().filename().string().find(".must_not_exist"), std::string::npos);
    }
}

// The good scene with another camera record.
fs::path scene_with_camera(const std::string& name, const std::string& camera) {
    good_scene();
    std::string text = scene_json();
    const std::size_t begin = text.find("\"camera\"");
    const std::size_t end = text.find('}', begin);
    text.replace(begin, end + 1 - begin, "\"camera\": " + camera);
    return write_file(name, text);
}

TEST(RenderCli, PixelFiltersAndCamerasWriteTheSameBytesForOneAndTwoThreads) {
    const fs::path lens = scene_with_camera(
        "lens.json",
        R"({"type": "thin-lens", "position": [0, 0.5, 3], "look_at": [0, 0.4, 0], "fov_y": 45,
            "aperture_radius": 0.1, "focus_distance": 2, "width": 24, "height": 16})");
    const fs::path ortho = scene_with_camera(
        "ortho.json",
        R"({"type": "orthographic", "position": [0, 0.5, 3], "look_at": [0, 0.4, 0],
            "view_height": 2, "width": 24, "height": 16})");
    for (const fs::path& scene : {lens, ortho}) {
        for (const char* filter : {"tent", "gaussian", "mitchell"}) {
            const fs::path a = dir() / "f1.exr", b = dir() / "f2.exr";
            const std::string args =
                "render " + scene.string() + " --spp 4 --pixel-filter " + filter + " -o ";
            ASSERT_EQ(
                radbake_test::run_radbake("--quiet --threads 1 " + args + a.string()).exit_code, 0)
                << filter;
            ASSERT_EQ(
                radbake_test::run_radbake("--quiet --threads 2 " + args + b.string()).exit_code, 0)
                << filter;
            EXPECT_EQ(file_bytes(a), file_bytes(b)) << scene << " " << filter;
        }
    }
}

TEST(RenderCli, TextureFiltersChangeTheImageAndKeepTheBytesForAnyThreadCount) {
    const std::string scene = std::string(RADBAKE_DATA_DIR) + "/scenes/checker-grazing.json";
    std::map<std::string, std::string> images;
    for (const char* filter : {"nearest", "anisotropic"}) {
        std::string bytes[2];
        for (int threads = 1; threads <= 2; ++threads) {
            const fs::path out = dir() / (std::string(filter) + std::to_string(threads) + ".exr");
            const auto r = radbake_test::run_radbake(
                "--quiet --threads " + std::to_string(threads) + " render " + scene +
                " --width 48 --height 32 --spp 2 --max-depth 0 --texture-filter " + filter +
                " -o " + out.string());
            ASSERT_EQ(r.exit_code, 0) << r.err;
            bytes[threads - 1] = file_bytes(out);
        }
        EXPECT_EQ(bytes[0], bytes[1]) << filter;
        images[filter] = bytes[0];
    }
    EXPECT_NE(images["nearest"], images["anisotropic"]);
}

TEST(RenderCli, BadCameraKeysNameTheKey) {
    const std::string start = R"({"position": [0, 0.5, 3], "look_at": [0, 0.4, 0], )";
    expect_input_error(
        scene_with_camera("c1.json", start + R"("type": "fisheye", "fov_y": 45})").string(),
        "camera.type");
    expect_input_error(scene_with_camera("c2.json", start + R"("type": "thin-lens", "fov_y": 45,
        "aperture_radius": -1, "focus_distance": 2})")
                           .string(),
                       "camera.aperture_radius");
    expect_input_error(scene_with_camera("c3.json", start + R"("type": "thin-lens", "fov_y": 45,
        "aperture_radius": 1, "focus_distance": 0})")
                           .string(),
                       "camera.focus_distance");
    expect_input_error(
        scene_with_camera("c4.json", start + R"("type": "orthographic", "view_height": -2})")
            .string(),
        "camera.view_height");
    expect_input_error(scene_with_camera("c5.json", start + R"("type": "orthographic",
        "view_height": 2, "fov_y": 45})")
                           .string(),
                       "camera.fov_y");
    expect_input_error(
        scene_with_camera("c6.json", start + R"("fov_y": 45, "aperture_radius": 1})").string(),
        "camera.aperture_radius");
    expect_input_error(
        scene_with_camera("c7.json", start + R"("type": "thin-lens", "fov_y": 45})").string(),
        "aperture_radius");
}

TEST(RenderCli, MissingSceneFile) {
    expect_input_error((dir() / "nothing_here.json").string(), "nothing_here.json");
}

TEST(RenderCli, MalformedObjLineNamesFileAndLine) {
    const fs::path obj = write_file("bad_line.obj", "v 0 0 0\nv 1 0 0\nv 0 1\nf 1 2 3\n");
    expect_input_error(obj.string(), "bad_line.obj:3");
}

TEST(RenderCli, NanVertex) {
    const fs::path obj = write_file("nan_vertex.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    expect_input_error(obj.string(), "nan_vertex.obj");
}

TEST(RenderCli, UnknownMaterial) {
    good_scene();
    const fs::path scene = write_file("unknown_material.json", scene_json("0.2", "chrom"));
    expect_input_error(scene.string(), "unknown_material.json");
}

TEST(RenderCli, NegativeRadius) {
    good_scene();
    const fs::path scene = write_file("negative_radius.json", scene_json("-0.2"));
    expect_input_error(scene.string(), "negative_radius.json");
}

TEST(RenderCli, BadOptions) {
    const std::string scene = good_scene().string();
    expect_input_error(scene + " --spp 0", "--spp");
    expect_input_error(scene + " --spp many", "--spp");
    expect_input_error(scene + " --max-depth -1", "--max-depth");
    expect_input_error(scene + " --width 0", "--width");
    expect_input_error(scene + " --integrator photon", "--integrator");
    expect_input_error(scene + " --pixel-filter lanczos", "--pixel-filter");
    expect_input_error(scene + " --texture-filter box", "--texture-filter");
    expect_input_error(scene + " --png " + (dir() / "x.jpg").string(), "--png");
    expect_input_error(scene + " --integrator whitted", "--bake");
    // Wrong output extension and a missing output folder.
    const fs::path png_out = dir() / "out.png";
    auto r = radbake_test::run_radbake("render " + scene + " -o " + png_out.string());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_FALSE(fs::exists(png_out));
    r = radbake_test::run_radbake("render " + scene + " -o " +
                                  (dir() / "no_dir" / "x.exr").string());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("no_dir"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace radbake
