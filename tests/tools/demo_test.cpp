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
    const bool display = std::getenv("DISPLAY") != nullptr;
    for (const char* file :
         {"view.png", "convergence.png", "convergence-time.png", "error-vs-time.png"}) {
        if (display) {
            EXPECT_TRUE(std::filesystem::exists(out / file)) << file << "\n" << output;
        }
    }
    for (const char* text :
         {"bake:", "Whitted --gi baked", "path tracer, 16 spp", "relMSE", "files in"}) {
        EXPECT_NE(output.find(text), std::string::npos) << text << "\n" << output;
    }
}

}  // namespace
