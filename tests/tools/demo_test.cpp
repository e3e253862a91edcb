// `radbake demo` end to end on the Cornell box at a small size: every file it lists is written
// (the pictures that need an X display only when there is one) and the summary names them.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "scratch.h"

namespace {

TEST(Demo, WritesEveryFileAndTheSummary) {
    const std::filesystem::path out = radbake_test::scratch_dir() / "out";
    std::filesystem::remove_all(out);
    const std::string command = std::string(RADBAKE_BINARY) + " demo --scene " + RADBAKE_DATA_DIR +
                                "/cornell-box/scene.json --out " + out.string() +
                                " --size 32 --reference-spp 64 --path-spp 4 16 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    std::string output;
    std::array<char, 512> buffer;
    while (std::fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
    const int status = pclose(pipe);
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 0) << output;
    for (const char* file :
         {"bake/bake.bin", "bake/radiosity.vtp", "bake/bake.json", "bake/baked.ply",
          "bake/baked.glb", "whitted.exr", "whitted.png", "whitted-direct.exr", "reference.exr",
          "reference.png", "compare-whitted.png", "compare-whitted-direct.png"}) {
        EXPECT_TRUE(std::filesystem::exists(out / file)) << file;
    }
    for (const char* text :
         {"bake:", "Whitted --gi baked", "path tracer, 16 spp", "relMSE", "files in"}) {
        EXPECT_NE(output.find(text), std::string::npos) << text << "\n" << output;
    }
    // The pictures that need an X display: without one the demo skips them (and says so), and so
    // does this test, visibly.
    if (!radbake_test::has_display()) {
        EXPECT_FALSE(std::filesystem::exists(out / "view.png"));
        GTEST_SKIP() << "no X display: view.png and the plots were not checked (run under "
                        "xvfb-run -a)";
    }
    for (const char* file :
         {"view.png", "convergence.png", "convergence-time.png", "error-vs-time.png"}) {
        EXPECT_TRUE(std::filesystem::exists(out / file)) << file << "\n" << output;
        EXPECT_GT(std::filesystem::file_size(out / file), 1000u) << file;
    }
}

}  // namespace
