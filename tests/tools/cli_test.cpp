// The command line as people type it, end to end on the real binary: global options on either
// side of the subcommand, warnings under --quiet, plans too large for memory refused at once,
// outputs that cannot be written refused before the work, and failed writes leave nothing.
#include "cli.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "mesh/image.h"

namespace radbake {
namespace {

namespace fs = std::filesystem;
using radbake_test::run_radbake;
using radbake_test::scratch_dir;
using radbake_test::write_file;

// The issue's case: the scene's only mesh has no faces, so there is no emitter either.
fs::path empty_scene() {
    write_file("empty.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    return write_file("empty.json", R"({
  "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "fov_y": 45, "width": 8, "height": 8},
  "materials": {"grey": {"type": "diffuse", "reflectance": 0.5}},
  "objects": [{"mesh": "empty.obj", "material": "grey"}]
})");
}

// No file in the scratch folder whose name starts with ".", other than the helper's own:
// write_atomically's temporaries are ".<stem>.tmp<pid>-<n><ext>".
bool no_temporaries() {
    for (const auto& e : fs::recursive_directory_iterator(scratch_dir())) {
        const std::string name = e.path().filename().string();
        if (name.find(".tmp") != std::string::npos) {
            ADD_FAILURE() << "temporary file left: " << e.path();
            return false;
        }
    }
    return true;
}

TEST(Cli, GlobalOptionsWorkBeforeAndAfterTheSubcommand) {
    const fs::path scene = radbake_test::write_lit_scene();
    const auto after = run_radbake("render " + scene.string() +
                                   " --integrator path --spp 4 --quiet --threads 1 -o after.exr");
    EXPECT_EQ(after.exit_code, 0) << after.err;
    EXPECT_EQ(after.out, "");  // --quiet after the subcommand took effect: no summary
    const auto before = run_radbake("--quiet --threads 1 render " + scene.string() +
                                    " --integrator path --spp 4 -o before.exr");
    EXPECT_EQ(before.exit_code, 0) << before.err;
    EXPECT_EQ(before.out, "");
    // Same options, same image, wherever they were typed.
    EXPECT_EQ(radbake_test::read_text(scratch_dir() / "after.exr"),
              radbake_test::read_text(scratch_dir() / "before.exr"));
    const auto loud = run_radbake("render " + scene.string() + " --spp 4 -o loud.exr");
    EXPECT_EQ(loud.exit_code, 0) << loud.err;
    EXPECT_NE(loud.out.find("rendered 16x12"), std::string::npos) << loud.out;
    // Every subcommand takes them after its name, and its --help lists them.
    for (const char* command : {"render", "bake", "compare", "view", "demo", "filter", "plot"}) {
        const auto help = run_radbake(std::string(command) + " --help");
        EXPECT_EQ(help.exit_code, 0) << command;
        for (const char* option : {"--quiet", "--threads", "--max-memory"}) {
            EXPECT_NE(help.out.find(option), std::string::npos) << command << " " << option;
        }
    }
    const auto bad = run_radbake("render " + scene.string() + " --threads -3 -o x.exr");
    EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

// `radbake plot` draws the curves of a JSON file; a bad file is one line naming its key, and
// no picture.
TEST(Cli, PlotDrawsTheCurvesOfAJsonFileAndNamesABadKey) {
    write_file("curves.json",
               R"({"title": "t", "x_label": "s", "y_label": "relMSE", "series": [
                   {"label": "a", "x": [1, 2, 4], "y": [1e-3, 5e-4, 2e-4]},
                   {"label": "b", "x": [1.5, 3], "y": [2e-4, 1e-4], "markers_only": true}]})");
    write_file("uneven.json", R"({"series": [{"x": [1, 2], "y": [1]}]})");
    const auto bad = run_radbake("plot uneven.json uneven.png");
    EXPECT_EQ(bad.exit_code, 2) << bad.err;
    EXPECT_EQ(radbake_test::line_count(bad.err), 1) << bad.err;
    EXPECT_NE(bad.err.find("uneven.json: series[0]: 2 x values and 1 y values"), std::string::npos)
        << bad.err;
    EXPECT_FALSE(fs::exists(scratch_dir() / "uneven.png"));
    // VTK charts render through X11; the suite runs under xvfb-run.
    if (!std::getenv("DISPLAY")) GTEST_SKIP() << "needs an X display (run under xvfb-run -a)";
    const auto good = run_radbake("plot curves.json curves.png --log-x --log-y");
    ASSERT_EQ(good.exit_code, 0) << good.err;
    EXPECT_GT(fs::file_size(scratch_dir() / "curves.png"), 2000u);
    EXPECT_EQ(radbake_test::read_text(scratch_dir() / "curves.png").substr(1, 3), "PNG");
}

TEST(Cli, QuietNeverSilencesWarnings) {
    const fs::path scene = empty_scene();
    for (const std::string& args :
         {"--quiet render " + scene.string() + " --spp 1 -o quiet.exr",
          "render " + scene.string() + " --spp 1 -o quiet2.exr --quiet",
          "render " + scene.string() + " --integrator whitted --bake nowhere -o w.exr -q",
          // view and demo load the scene too; each then fails (no .vtp; nothing to bake).
          "view nowhere.vtp --scene " + scene.string() + " -o v.png -q",
          "demo --scene " + scene.string() + " --out demo --size 8 -q"}) {
        const auto r = run_radbake(args);
        EXPECT_NE(r.err.find("empty.obj: no faces to render"), std::string::npos) << args << r.err;
        EXPECT_NE(r.err.find("no emitter"), std::string::npos) << args << r.err;
        EXPECT_EQ(r.out, "") << args;
    }
    // A bake of a scene without an emitter warns too, under --quiet, before it fails or runs.
    write_file("dark.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    const auto bake = run_radbake("bake dark.obj -o dark-bake --patches 20 --quiet");
    EXPECT_NE(bake.err.find("no emitter"), std::string::npos) << bake.err;
    EXPECT_EQ(bake.out, "");
}

TEST(Cli, ScenesAtTheCoordinateBoundBakeAndRender) {
    // The bound (1e15, mesh::k_max_coordinate) is safe for Embree: a camera and a lamp near it
    // bake and render with both integrators (at 1e18 Embree aborted on an assertion).
    radbake_test::write_lit_scene();
    write_file("far.json", R"({
  "camera": {"position": [1e15, 1e15, -1e15], "look_at": [0, 0.4, 0], "fov_y": 45,
             "width": 16, "height": 12},
  "materials": {"floor": {"type": "diffuse", "reflectance": 0.5},
                "lamp": {"type": "diffuse", "reflectance": 0.5, "emission": 10}},
  "objects": [{"mesh": "floor.obj", "material": "floor"},
              {"mesh": "lamp.obj", "material": "lamp",
               "transform": {"translate": [-9e14, 0, 9e14]}}]
})");
    EXPECT_EQ(run_radbake("render far.json --spp 4 -o far.exr -q").exit_code, 0);
    EXPECT_EQ(run_radbake("bake far.json --patches 100 -o far -q").exit_code, 0);
    EXPECT_EQ(run_radbake("render far.json --integrator whitted --bake far -o w.exr -q").exit_code,
              0);
    const radbake::Image image = radbake::read_exr(scratch_dir() / "w.exr");
    for (const Rgb& p : image.pixels) EXPECT_TRUE(p.allFinite());
}

TEST(Cli, PlansTooLargeForMemoryExitTwoAtOnceWithTheEstimateAndTheLimit) {
    const fs::path scene = radbake_test::write_lit_scene();
    // The issue's two cases, with the default limit (80% of physical memory).
    const auto bake = run_radbake("bake " + scene.string() + " --patches 200000000 -o big");
    EXPECT_EQ(bake.exit_code, 2) << bake.err;
    EXPECT_EQ(radbake_test::line_count(bake.err), 1) << bake.err;
    EXPECT_NE(bake.err.find("a bake of at least 200000000 patches needs at least"),
              std::string::npos)
        << bake.err;
    EXPECT_NE(bake.err.find("GB, more than the limit of"), std::string::npos) << bake.err;
    EXPECT_NE(bake.err.find("--max-memory, default 80% of physical memory"), std::string::npos);
    EXPECT_FALSE(fs::exists(scratch_dir() / "big"));
    // --patch-size: the fewest patches it allows, the diffuse area 4.36 over sqrt(3)/4 L^2.
    const auto size = run_radbake("bake " + scene.string() + " --patch-size 1e-6 -o tiny");
    EXPECT_EQ(size.exit_code, 2) << size.err;
    EXPECT_NE(size.err.find("--patch-size 1e-06: a bake of at least 1006898"), std::string::npos)
        << size.err;
    EXPECT_FALSE(fs::exists(scratch_dir() / "tiny"));
    // --min-patch-size: the hierarchical bake's roots are cut to 16 of it first.
    const auto roots = run_radbake("bake " + scene.string() +
                                   " --method hierarchical --min-patch-size 1e-7 -o roots");
    EXPECT_EQ(roots.exit_code, 2) << roots.err;
    EXPECT_EQ(radbake_test::line_count(roots.err), 1) << roots.err;
    EXPECT_NE(roots.err.find("--min-patch-size 1e-07: a hierarchical bake of at least"),
              std::string::npos)
        << roots.err;
    EXPECT_FALSE(fs::exists(scratch_dir() / "roots"));

    const auto render =
        run_radbake("render " + scene.string() + " --width 200000 --height 200000 -o big.exr");
    EXPECT_EQ(render.exit_code, 2) << render.err;
    EXPECT_EQ(radbake_test::line_count(render.err), 1) << render.err;
    // 4e10 pixels of 36 bytes (float image, double sums of the path tracer).
    EXPECT_NE(render.err.find("a 200000x200000 render needs at least 1.44e+03 GB, more than the "
                              "limit of"),
              std::string::npos)
        << render.err;
    // With memory to spare, 2.5e9 pixels is still more than the renderers' pixel index holds.
    const auto pixels = run_radbake("render " + scene.string() +
                                    " --width 50000 --height 50000 -o big.exr --max-memory 1e6");
    EXPECT_EQ(pixels.exit_code, 2) << pixels.err;
    EXPECT_EQ(pixels.err,
              "radbake: error: --width x --height: 50000x50000 is 2500000000 pixels, "
              "more than the limit of 2147483647\n");
    // Within the pixel index but not within memory: 40000 x 40000 x 36 bytes = 57.6 GB, and
    // --max-memory lowers the bound of a render that would otherwise fit.
    const auto large = run_radbake("render " + scene.string() +
                                   " --width 40000 --height 40000 -o large.exr --max-memory 50");
    EXPECT_EQ(large.exit_code, 2) << large.err;
    EXPECT_NE(large.err.find("a 40000x40000 render needs at least 57.6 GB, more than the limit "
                             "of 50 GB (--max-memory)"),
              std::string::npos)
        << large.err;
    const auto small =
        run_radbake("render " + scene.string() + " --spp 1 -o small.exr --max-memory 0.000001");
    EXPECT_EQ(small.exit_code, 2) << small.err;
    EXPECT_NE(small.err.find("a 16x12 render needs at least 6.91e-06 GB"), std::string::npos)
        << small.err;
    EXPECT_FALSE(fs::exists(scratch_dir() / "small.exr"));
    EXPECT_EQ(
        run_radbake("render " + scene.string() + " --spp 1 -o ok.exr --max-memory 1").exit_code, 0);
}

TEST(Cli, OutputsThatCannotBeFilesAreRefusedBeforeTheWork) {
    const fs::path scene = radbake_test::write_lit_scene();
    fs::create_directories(scratch_dir() / "folder.exr");
    const auto dir = run_radbake("render " + scene.string() + " -o folder.exr");
    EXPECT_EQ(dir.exit_code, 2);
    EXPECT_EQ(dir.err,
              "radbake: error: -o: folder.exr is a folder; give the name of a file to "
              "write\n");
    fs::remove(scratch_dir() / "fifo.png");  // from an earlier run
    ASSERT_EQ(mkfifo((scratch_dir() / "fifo.png").c_str(), 0600), 0);
    const auto fifo = run_radbake("render " + scene.string() + " -o a.exr --png fifo.png");
    EXPECT_EQ(fifo.exit_code, 2);
    EXPECT_EQ(fifo.err,
              "radbake: error: --png: fifo.png is a FIFO; give the name of a file to "
              "write\n");
    EXPECT_TRUE(fs::is_fifo(scratch_dir() / "fifo.png"));
    EXPECT_FALSE(fs::exists(scratch_dir() / "a.exr"));
    const auto device = run_radbake("render " + scene.string() + " -o /dev/null");
    EXPECT_EQ(device.exit_code, 2);  // does not end in .exr
    const auto null_heatmap =
        run_radbake("compare x.exr y.exr --heatmap /dev/null");  // refused before reading
    EXPECT_EQ(null_heatmap.err,
              "radbake: error: --heatmap: /dev/null is a device; give the name "
              "of a file to write\n");
    fs::create_directory(scratch_dir() / "folder.png");
    const auto folder_output =
        run_radbake("filter x.exr folder.png --kernel sobel");  // refused before reading
    EXPECT_EQ(folder_output.err,
              "radbake: error: output: folder.png is a folder; give the name of a file to "
              "write\n");
    // bake -o names a folder; a file there is not one.
    write_file("file", "x");
    const auto bake = run_radbake("bake " + scene.string() + " -o file");
    EXPECT_EQ(bake.exit_code, 2);
    EXPECT_EQ(bake.err, "radbake: error: -o file: exists and is not a folder\n");
}

TEST(Cli, PlotWithoutADisplayIsRefusedBeforeTheBake) {
    const fs::path scene = radbake_test::write_lit_scene();
    const auto r =
        run_radbake("bake " + scene.string() + " -o plot-bake --plot plot.png", "env -u DISPLAY");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(radbake_test::line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--plot plot.png needs an X display"), std::string::npos) << r.err;
    // Refused before the bake: not even the output folder was made.
    EXPECT_FALSE(fs::exists(scratch_dir() / "plot-bake"));
}

// A full disk, by the file-size limit: writes past `ulimit -f` blocks of 512 bytes fail with
// EFBIG (SIGXFSZ ignored), as they would with ENOSPC.
const std::string k_small_disk = "trap '' XFSZ; ulimit -f 2;";

TEST(Cli, AFullDiskLeavesNoOutputAndNoTemporary) {
    const fs::path scene = radbake_test::write_lit_scene();
    // 1 KiB: the EXR of a 16 x 12 image fits, a 512 x 512 PNG of noise-free gradients does not.
    const auto png = run_radbake(
        "render " + scene.string() + " --spp 1 --width 512 --height 512 -o big.exr --png big.png",
        k_small_disk);
    EXPECT_EQ(png.exit_code, 2) << png.err;
    EXPECT_EQ(radbake_test::line_count(png.err), 1) << png.err;
    EXPECT_NE(png.err.find("cannot write"), std::string::npos) << png.err;
    EXPECT_FALSE(fs::exists(scratch_dir() / "big.png"));

    ASSERT_EQ(run_radbake("render " + scene.string() +
                          " --spp 1 --width 400 --height 300 -o "
                          "a.exr -q")
                  .exit_code,
              0);
    ASSERT_EQ(run_radbake("render " + scene.string() +
                          " --spp 2 --seed 9 --width 400 --height "
                          "300 -o b.exr -q")
                  .exit_code,
              0);
    for (const char* option : {"--heatmap", "--sheet"}) {
        const auto r =
            run_radbake(std::string("compare a.exr b.exr ") + option + " out.png", k_small_disk);
        EXPECT_EQ(r.exit_code, 2) << option << r.err;
        EXPECT_EQ(radbake_test::line_count(r.err), 1) << r.err;
        EXPECT_NE(r.err.find("out.png: cannot write (File too large)"), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(scratch_dir() / "out.png"));
    }
    // A bake's checkpoint is written first: its rows for 200 patches are larger than 1 KiB.
    const auto checkpointed =
        run_radbake("bake " + scene.string() + " --patches 200 -o full", k_small_disk);
    EXPECT_EQ(checkpointed.exit_code, 2) << checkpointed.err;
    EXPECT_EQ(radbake_test::line_count(checkpointed.err), 1) << checkpointed.err;
    EXPECT_NE(checkpointed.err.find("full/checkpoint/rows.bin: cannot write (File too large)"),
              std::string::npos)
        << checkpointed.err;
    // Without checkpoints, the bake's files: radiosity.vtp (staged first) of 200 patches is
    // larger than 1 KiB; the message names the file in the folder, not its staged copy.
    const auto bake = run_radbake(
        "bake " + scene.string() + " --patches 200 --checkpoint-interval 0 -o full", k_small_disk);
    EXPECT_EQ(bake.exit_code, 2) << bake.err;
    EXPECT_EQ(radbake_test::line_count(bake.err), 1) << bake.err;
    EXPECT_NE(bake.err.find("radbake: error: full/radiosity.vtp: cannot write"), std::string::npos)
        << bake.err;
    EXPECT_FALSE(fs::exists(scratch_dir() / "full" / "bake.bin"));
    EXPECT_TRUE(no_temporaries());
}

}  // namespace
}  // namespace radbake
