// `radbake view` as a user runs it: PNGs of the requested size from a fixture and from a real
// `radbake bake` of the Cornell box seen through the scene camera (lamp brightest where the
// camera puts it), and exit code 2 with a one-line message for a missing or malformed .vtp, a
// missing X display (with the xvfb-run hint) and bad options.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>

#include "mesh/scene_loader.h"
#include "scratch.h"
#include "view_fixture.h"
#include "view_png.h"

namespace fs = std::filesystem;
using radbake::test::Rgb8Image;

namespace {

constexpr auto scratch = radbake_test::scratch_file;

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

struct Outcome {
    int exit_code = -1;
    std::string out, err;
};

// Runs the radbake binary with `args` (shell words), `env` prefixed (e.g. "env -u DISPLAY").
Outcome run_radbake(const std::string& args, const std::string& env = "") {
    static int counter = 0;
    // Per process: ctest runs the tests of this program in parallel processes.
    const std::string tag = std::to_string(getpid()) + "-" + std::to_string(counter++);
    const fs::path out = scratch("stdout-" + tag + ".txt");
    const fs::path err = scratch("stderr-" + tag + ".txt");
    const std::string command = env + " " + quoted(RADBAKE_BINARY) + " " + args + " > " +
                                quoted(out) + " 2> " + quoted(err);
    const int status = std::system(command.c_str());
    Outcome run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    auto slurp = [](const fs::path& p) {
        std::ifstream in(p);
        return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    };
    run.out = slurp(out);
    run.err = slurp(err);
    return run;
}

std::size_t line_count(const std::string& text) {
    std::size_t n = 0;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) n += !line.empty();
    return n;
}

const fs::path& fixture_vtp() {
    static const fs::path path = [] {
        const fs::path p = scratch("fixture/radiosity.vtp");
        radbake::test::write_fixture_vtp(radbake::test::cornell_fixture(), p);
        return p;
    }();
    return path;
}

const fs::path k_scene = fs::path(RADBAKE_DATA_DIR) / "cornell-box" / "scene.json";

// A real bake of the Cornell box, made once for the tests that need one (about 1 s).
const fs::path& cornell_bake() {
    static const fs::path dir = [] {
        const fs::path d = scratch("cornell-bake");
        fs::create_directories(d);
        const Outcome run =
            run_radbake("-q bake " + quoted(k_scene) + " -o " + quoted(d) + " --patches 1500");
        if (run.exit_code != 0) {
            ADD_FAILURE() << "the helper bake failed: " << run.err;
            return fs::path();
        }
        return d;
    }();
    return dir;
}

}  // namespace

TEST(ViewCommand, WritesAPngOfTheRequestedSize) {
    REQUIRE_DISPLAY();
    const fs::path png = scratch("sized.png");
    fs::remove(png);
    const Outcome run = run_radbake("view " + quoted(fixture_vtp()) + " -o " + quoted(png) +
                                    " --width 200 --height 150 --azimuth 20 --elevation 10");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const Rgb8Image image = radbake::test::read_png_rgb(png);
    EXPECT_EQ(image.width, 200);
    EXPECT_EQ(image.height, 150);
    EXPECT_GT(image.distinct_colours(), 10u);
}

TEST(ViewCommand, CornellBakeThroughTheSceneCamera) {
    REQUIRE_DISPLAY();
    const fs::path bake = cornell_bake();
    ASSERT_FALSE(bake.empty()) << "radbake bake failed";
    ASSERT_TRUE(fs::exists(bake / "radiosity.vtp"));
    const radbake::mesh::Camera camera = radbake::mesh::load_scene(k_scene).camera;

    // The bake folder stands for its radiosity.vtp; the size is the scene camera's.
    const fs::path png = scratch("cornell.png");
    fs::remove(png);
    Outcome run = run_radbake("view " + quoted(bake) + " -o " + quoted(png) + " --scene " +
                              quoted(k_scene) + " --shading flat");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const Rgb8Image image = radbake::test::read_png_rgb(png);
    ASSERT_EQ(image.width, camera.width);
    ASSERT_EQ(image.height, camera.height);
    EXPECT_GT(image.distinct_colours(), 100u);
    const auto lamp = radbake::test::check_lamp(image, camera);
    EXPECT_GT(lamp.outline_area, 50.0);
    EXPECT_TRUE(lamp.brightest_on_lamp);
    EXPECT_GT(lamp.dimmest_inside, 250.0);
    EXPECT_LT(lamp.brightest_outside, 0.9 * lamp.dimmest_inside);

    // The view is what the renderer shows: a flat-shaded Whitted render of the same bake (each
    // patch's radiosity / pi through radbake::to_srgb) agrees pixel for pixel except where the
    // render's 4 samples per pixel blend patch boundaries and silhouettes, and at the border,
    // where the view's background is grey. Measured: 90% of inner pixels within 2 of 255.
    const fs::path render_png = scratch("cornell_flat.png");
    fs::remove(render_png);
    run = run_radbake("-q render " + quoted(k_scene) + " --integrator whitted --bake " +
                      quoted(bake) + " --shading flat --spp 4 -o " +
                      quoted(scratch("cornell_flat.exr")) + " --png " + quoted(render_png));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const Rgb8Image render = radbake::test::read_png_rgb(render_png);
    ASSERT_EQ(render.width, image.width);
    ASSERT_EQ(render.height, image.height);
    std::size_t inner = 0, close = 0;
    for (int y = 3; y < image.height - 3; ++y) {
        for (int x = 3; x < image.width - 3; ++x, ++inner) {
            const auto p = image.at(x, y), q = render.at(x, y);
            close += std::abs(p[0] - q[0]) <= 2 && std::abs(p[1] - q[1]) <= 2 &&
                     std::abs(p[2] - q[2]) <= 2;
        }
    }
    EXPECT_GT(double(close) / double(inner), 0.8);

    // Smooth shading (the default) is the smooth Whitted render of the bake: VTK interpolates
    // the corners' sRGB colours, the render the radiance before its tone map, and the two differ
    // by a unit or two of 255 where the radiance bends. Measured: 95% within 2 of 255.
    const fs::path smooth_png = scratch("cornell_smooth.png");
    const fs::path smooth_render = scratch("cornell_smooth_render.png");
    run = run_radbake("view " + quoted(bake) + " -o " + quoted(smooth_png) + " --scene " +
                      quoted(k_scene));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    run = run_radbake("-q render " + quoted(k_scene) + " --integrator whitted --bake " +
                      quoted(bake) + " --spp 4 -o " + quoted(scratch("cornell_smooth.exr")) +
                      " --png " + quoted(smooth_render));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const Rgb8Image smooth = radbake::test::read_png_rgb(smooth_png);
    const Rgb8Image smooth_reference = radbake::test::read_png_rgb(smooth_render);
    std::size_t smooth_close = 0, flat_close = 0;
    for (int y = 3; y < image.height - 3; ++y) {
        for (int x = 3; x < image.width - 3; ++x) {
            const auto q = smooth_reference.at(x, y);
            for (const auto& [picture, count] :
                 {std::pair{&smooth, &smooth_close}, std::pair{&image, &flat_close}}) {
                const auto p = picture->at(x, y);
                *count += std::abs(p[0] - q[0]) <= 2 && std::abs(p[1] - q[1]) <= 2 &&
                          std::abs(p[2] - q[2]) <= 2;
            }
        }
    }
    EXPECT_GT(double(smooth_close) / double(inner), 0.85);
    EXPECT_LT(flat_close, smooth_close);  // the flat view is not what the smooth render shows
    RecordProperty("smooth_within_2", std::to_string(double(smooth_close) / double(inner)));

    // --edges draws the bake's patch edges over the same picture.
    const fs::path edged = scratch("cornell_edges.png");
    run = run_radbake("view " + quoted(bake / "radiosity.vtp") + " -o " + quoted(edged) +
                      " --edges --scene " + quoted(k_scene));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const Rgb8Image with_edges = radbake::test::read_png_rgb(edged);
    std::size_t differing = 0;
    for (std::size_t i = 0; i < image.rgb.size(); i += 3) {
        differing += image.rgb[i] != with_edges.rgb[i] ||
                     image.rgb[i + 1] != with_edges.rgb[i + 1] ||
                     image.rgb[i + 2] != with_edges.rgb[i + 2];
    }
    EXPECT_GT(differing, image.rgb.size() / 3 / 50);

    // False colour of the radiosity on a log scale, and of the interpolated point radiance.
    for (const std::string args : {"--array radiosity --log", "--array point:radiance"}) {
        const fs::path false_png = scratch("cornell_false.png");
        fs::remove(false_png);
        run = run_radbake("view " + quoted(bake) + " -o " + quoted(false_png) + " " + args +
                          " --scene " + quoted(k_scene));
        ASSERT_EQ(run.exit_code, 0) << args << ": " << run.err;
        EXPECT_GT(radbake::test::read_png_rgb(false_png).distinct_colours(), 50u) << args;
    }
}

TEST(ViewCommand, MissingVtpExitsTwoNamingTheFile) {
    const fs::path missing = scratch("nowhere/radiosity.vtp");
    const Outcome run = run_radbake("view " + quoted(missing) + " -o " + quoted(scratch("x.png")));
    EXPECT_EQ(run.exit_code, 2);
    EXPECT_NE(run.err.find(missing.string()), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("no such file"), std::string::npos) << run.err;
    EXPECT_EQ(line_count(run.err), 1u) << run.err;
}

TEST(ViewCommand, MalformedVtpExitsTwoNamingTheFile) {
    const fs::path garbage = scratch("garbage.vtp");
    std::ofstream(garbage) << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\"><PolyData>\n";
    std::vector<fs::path> bad = {garbage};
    // A real bake's .vtp (appended, compressed binary) cut short.
    ASSERT_FALSE(cornell_bake().empty()) << "radbake bake failed";
    {
        std::ifstream in(cornell_bake() / "radiosity.vtp", std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
        const fs::path cut = scratch("cut.vtp");
        std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 2 / 3);
        bad.push_back(cut);
    }
    for (const fs::path& file : bad) {
        const fs::path png = scratch("never.png");
        const Outcome run = run_radbake("view " + quoted(file) + " -o " + quoted(png));
        EXPECT_EQ(run.exit_code, 2) << file << ": " << run.err;
        EXPECT_NE(run.err.find(file.string()), std::string::npos) << run.err;
        EXPECT_EQ(line_count(run.err), 1u) << run.err;
        EXPECT_FALSE(fs::exists(png));
    }
}

TEST(ViewCommand, NoDisplayExitsTwoWithTheHeadlessHint) {
    const fs::path png = scratch("headless.png");
    fs::remove(png);
    for (const std::string env : {"env -u DISPLAY", "env DISPLAY=:9987"}) {
        const Outcome run =
            run_radbake("view " + quoted(fixture_vtp()) + " -o " + quoted(png), env);
        EXPECT_EQ(run.exit_code, 2) << env << ": " << run.err;
        EXPECT_NE(run.err.find("no X display"), std::string::npos) << run.err;
        EXPECT_NE(run.err.find("xvfb-run -a radbake view"), std::string::npos) << run.err;
        EXPECT_EQ(line_count(run.err), 1u) << run.err;
        EXPECT_FALSE(fs::exists(png));
    }
    // Without -o (the interactive window) too, and before any window is tried.
    const Outcome run = run_radbake("view " + quoted(fixture_vtp()), "env -u DISPLAY");
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_NE(run.err.find("xvfb-run -a radbake view"), std::string::npos) << run.err;
}

TEST(ViewCommand, BadOptionsExitTwo) {
    const std::string vtp = quoted(fixture_vtp());
    const std::string png = " -o " + quoted(scratch("bad.png"));
    for (const std::string& args :
         std::vector<std::string>{"--array radiosty", "--elevation 100", "--width 0", "--height -5",
                                  "--exposure x", "--scene " + quoted(scratch("no-scene.json"))}) {
        const Outcome run = run_radbake("view " + vtp + png + " " + args);
        EXPECT_EQ(run.exit_code, 2) << args << ": " << run.err;
        EXPECT_FALSE(run.err.empty()) << args;
    }
    const Outcome run = run_radbake("view " + vtp + png + " --array radiosty");
    EXPECT_NE(run.err.find("radiosty"), std::string::npos) << run.err;
    EXPECT_EQ(line_count(run.err), 1u) << run.err;
}

TEST(ViewCommand, HelpListsTheOptions) {
    const Outcome run = run_radbake("view --help");
    EXPECT_EQ(run.exit_code, 0);
    for (const char* option : {"--output", "--width", "--height", "--array", "--log", "--exposure",
                               "--edges", "--scene", "--azimuth", "--elevation", "xvfb-run"}) {
        EXPECT_NE(run.out.find(option), std::string::npos) << option;
    }
}

TEST(ViewCommand, DocumentedExamplesRun) {
    REQUIRE_DISPLAY();
    // The first ```sh block of docs/view.md, one command a line, run in order from a folder
    // whose data/ is the project's. The suite already has a display, so `xvfb-run -a` is dropped.
    std::ifstream doc(fs::path(RADBAKE_DATA_DIR).parent_path() / "docs" / "view.md");
    ASSERT_TRUE(doc.good());
    std::vector<std::string> commands;
    bool in_block = false;
    for (std::string line; std::getline(doc, line);) {
        if (!in_block && line == "```sh") {
            in_block = true;
        } else if (in_block && line.rfind("```", 0) == 0) {
            break;
        } else if (in_block && !line.empty()) {
            commands.push_back(line);
        }
    }
    ASSERT_GE(commands.size(), 3u);
    const fs::path folder = scratch("docs");
    fs::remove_all(folder);
    fs::create_directories(folder);
    fs::create_directory_symlink(RADBAKE_DATA_DIR, folder / "data");
    for (std::string command : commands) {
        const std::string xvfb = "xvfb-run -a ";
        if (command.rfind(xvfb, 0) == 0) command = command.substr(xvfb.size());
        ASSERT_EQ(command.rfind("radbake ", 0), 0u) << command;
        const Outcome run = run_radbake("-q " + command.substr(8), "cd " + quoted(folder) + " &&");
        EXPECT_EQ(run.exit_code, 0) << command << ": " << run.err;
        const auto o = command.find(" -o ");
        ASSERT_NE(o, std::string::npos) << command;
        const std::string output = command.substr(o + 4, command.find(' ', o + 4) - (o + 4));
        EXPECT_TRUE(fs::exists(folder / output)) << command;
    }
    const Rgb8Image outside = radbake::test::read_png_rgb(folder / "out" / "outside.png");
    EXPECT_EQ(outside.width, 800);
    EXPECT_EQ(outside.height, 600);
}

TEST(ViewCommand, WithoutOutputAWindowOpensAndWaits) {
    REQUIRE_DISPLAY();
    // The interactive window: the key help is printed, then the window stays open (the event
    // loop waits for the user) until the process is stopped.
    const fs::path out = scratch("window-stdout-" + std::to_string(getpid()) + ".txt");
    const fs::path err = scratch("window-stderr-" + std::to_string(getpid()) + ".txt");
    const std::string vtp = fixture_vtp().string();
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        if (!std::freopen(out.c_str(), "w", stdout) || !std::freopen(err.c_str(), "w", stderr)) {
            _exit(127);
        }
        execl(RADBAKE_BINARY, "radbake", "view", vtp.c_str(), "--width", "320", "--height", "240",
              static_cast<char*>(nullptr));
        _exit(127);
    }
    auto slurp = [](const fs::path& p) {
        std::ifstream in(p);
        return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    };
    auto exited = [&] {
        int status = 0;
        return waitpid(child, &status, WNOHANG) == child;
    };
    bool help = false, gone = false;
    for (int i = 0; i < 200 && !help && !gone; ++i) {  // up to 20 s on a loaded machine
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        help = slurp(out).find("keys: c true/false colour") != std::string::npos;
        gone = exited();
    }
    EXPECT_TRUE(help) << slurp(err);
    // Opening the window takes well under a second here; a crash in it would end the process.
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    gone = gone || exited();
    EXPECT_FALSE(gone) << "the window closed by itself: " << slurp(err);
    if (!gone) {
        kill(child, SIGTERM);
        int status = 0;
        waitpid(child, &status, 0);
    }
}
