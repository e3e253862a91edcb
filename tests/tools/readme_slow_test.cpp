// The README's usage examples run as written (from a scratch folder, with B and S pointing at
// this build and the bundled Cornell box), so they cannot drift from what radbake does. The line
// that opens an interactive window is left out; a test of its own covers the window.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "scratch.h"

namespace fs = std::filesystem;

namespace {

/// The first ```sh block after the heading `## Using radbake`.
std::string usage_block() {
    std::ifstream in(fs::path(RADBAKE_DATA_DIR).parent_path() / "README.md");
    std::stringstream text;
    text << in.rdbuf();
    const std::string readme = text.str();
    const std::size_t section = readme.find("## Using radbake");
    if (section == std::string::npos) return {};
    const std::size_t begin = readme.find("```sh\n", section);
    if (begin == std::string::npos) return {};
    const std::size_t end = readme.find("```", begin + 6);
    return readme.substr(begin + 6, end - begin - 6);
}

}  // namespace

TEST(Readme, UsageExamplesRun) {
    if (!std::getenv("DISPLAY")) GTEST_SKIP() << "the view example needs an X display";
    const std::string block = usage_block();
    ASSERT_NE(block.find("$B bake"), std::string::npos) << "no usage block in README.md";
    // Empty, so files left by an earlier run cannot stand in for this one's.
    const fs::path dir = radbake_test::scratch_dir();
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path root = fs::path(RADBAKE_DATA_DIR).parent_path();
    std::ofstream script(dir / "usage.sh");
    script << "set -euo pipefail\ncd '" << dir.string() << "'\n"
           << "cp -r '" << (root / "data").string() << "' data\n"
           << "mkdir -p build && ln -sf '" << RADBAKE_BINARY
           << "' build/radbake\n"
           // The suite already runs under an X server.
           << "xvfb-run() { shift; \"$@\"; }\n";
    std::istringstream lines(block);
    std::string line;
    int commands = 0;
    while (std::getline(lines, line)) {
        if (line.find("interactive window") != std::string::npos) continue;
        script << line << "\n";
        ++commands;
    }
    script.close();
    EXPECT_GE(commands, 8);
    const std::string command =
        "bash '" + (dir / "usage.sh").string() + "' > '" + (dir / "usage.log").string() + "' 2>&1";
    const int status = std::system(command.c_str());
    std::ifstream log(dir / "usage.log");
    std::stringstream output;
    output << log.rdbuf();
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << output.str();
    for (const char* file :
         {"bake/radiosity.vtp", "fbake/bake.json", "hbake/bake.json", "convergence.png",
          "convergence-time.png", "whitted.png", "direct.exr", "reference.png", "sheet.png",
          "heat.png", "view.png", "model.exr", "edges.png"}) {
        EXPECT_TRUE(fs::exists(dir / file)) << file << "\n" << output.str();
    }
}
