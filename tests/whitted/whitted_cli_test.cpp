// `radbake render --integrator whitted` end to end: a bake made by `radbake bake` renders; the
// same bake with another scene, a missing bake or bad options exit 2 without writing output.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "mesh/image.h"
#include "scratch.h"

namespace {

const std::filesystem::path k_data = RADBAKE_DATA_DIR;
// ctest runs each test case as its own process, possibly in parallel: one folder per process.
const std::filesystem::path k_tmp =
    radbake_test::program_tmp() / ("run-" + std::to_string(getpid()));

struct RunResult {
    int code;
    std::string output;  ///< stdout and stderr
};

RunResult run(const std::string& arguments) {
    const std::string command = std::string(RADBAKE_BINARY) + " " + arguments + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    std::string output;
    std::array<char, 512> buffer;
    while (std::fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
    const int status = pclose(pipe);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

class WhittedCli : public ::testing::Test {
protected:
    static void TearDownTestSuite() { std::filesystem::remove_all(k_tmp); }
    static void SetUpTestSuite() {
        std::filesystem::create_directories(k_tmp);
        const RunResult result = run("-q bake " + (k_data / "cornell-box/scene.json").string() +
                                     " --patches 2000 -o " + (k_tmp / "bake").string());
        ASSERT_EQ(result.code, 0) << result.output;
    }
    const std::string scene = (k_data / "cornell-box/scene.json").string();
    const std::string bake = (k_tmp / "bake").string();
};

TEST_F(WhittedCli, RendersOnTheBake) {
    const std::filesystem::path out = k_tmp / "whitted.exr", png = k_tmp / "whitted.png";
    std::filesystem::remove(out);
    const RunResult r = run("render " + scene + " --integrator whitted --bake " + bake +
                            " --spp 4 --width 64 --height 48 --gi direct+baked --shading flat "
                            "--fresnel schlick --max-depth 3 -o " +
                            out.string() + " --png " + png.string());
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(std::filesystem::exists(png));
    EXPECT_NE(r.output.find("64x48"), std::string::npos) << r.output;
    // The render agrees with a second estimator, the path tracer, on the mean radiance of the
    // image per channel: within 5% (measured: 0.7% or less at 2,000 patches).
    const std::filesystem::path path_out = k_tmp / "path.exr";
    ASSERT_EQ(run("-q render " + scene + " --integrator path --spp 256 --width 64 --height 48 -o " +
                  path_out.string())
                  .code,
              0);
    const radbake::Image whitted = radbake::read_exr(out);
    const radbake::Image path = radbake::read_exr(path_out);
    ASSERT_EQ(whitted.width, 64);
    ASSERT_EQ(whitted.height, 48);
    for (int c = 0; c < 3; ++c) {
        double w = 0, p = 0;
        for (std::size_t i = 0; i < whitted.pixels.size(); ++i) {
            w += whitted.pixels[i][c];
            p += path.pixels[i][c];
        }
        RecordProperty("mean_ratio_" + std::to_string(c), std::to_string(w / p));
        EXPECT_NEAR(w / p, 1.0, 0.05) << "channel " << c;
    }
}

TEST_F(WhittedCli, BakeOfAnotherSceneExitsTwo) {
    const std::filesystem::path out = k_tmp / "other.exr";
    std::filesystem::remove(out);
    const RunResult r = run("render " + (k_data / "scenes/cornell-mirror.json").string() +
                            " --integrator whitted --bake " + bake + " -o " + out.string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("bake " + bake + " was made for another scene"), std::string::npos)
        << r.output;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(WhittedCli, BadInputExitsTwo) {
    const std::string out = (k_tmp / "bad.exr").string();
    EXPECT_EQ(run("render " + scene + " --integrator whitted -o " + out).code, 2);
    EXPECT_EQ(run("render " + scene + " --integrator whitted --bake " +
                  (k_tmp / "nothing").string() + " -o " + out)
                  .code,
              2);
    EXPECT_EQ(
        run("render " + scene + " --integrator whitted --bake " + bake + " --gi direct -o " + out)
            .code,
        2);
    EXPECT_EQ(run("render " + scene + " --integrator whitted --bake " + bake +
                  " --shading phong -o " + out)
                  .code,
              2);
    EXPECT_EQ(run("render " + scene + " --integrator whitted --bake " + bake +
                  " --fresnel fast -o " + out)
                  .code,
              2);
    EXPECT_EQ(
        run("render " + scene + " --integrator whitted --bake " + bake + " --spp 0 -o " + out).code,
        2);
    EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
