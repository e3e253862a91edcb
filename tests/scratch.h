#pragma once
// A scratch folder of the running test's own. ctest runs the tests of one program as separate
// processes in parallel, so tests must not share file names.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace radbake_test {

/// RADBAKE_TEST_TMP_ROOT/<test program>: the running program's own folder (not created). The
/// root is one path for every program, so that they can share one precompiled header.
inline std::filesystem::path program_tmp() {
    static const std::filesystem::path dir =
        std::filesystem::path(RADBAKE_TEST_TMP_ROOT) /
        std::filesystem::read_symlink("/proc/self/exe").filename();
    return dir;
}

/// program_tmp()/<Suite.Test> (created), or .../pid-<pid> outside a test body.
inline std::filesystem::path scratch_dir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string leaf = info ? std::string(info->test_suite_name()) + "." + info->name()
                            : "pid-" + std::to_string(getpid());
    for (char& c : leaf) {
        if (c == '/') c = '_';  // parameterised tests
    }
    const std::filesystem::path dir = program_tmp() / leaf;
    std::filesystem::create_directories(dir);
    return dir;
}

/// scratch_dir()/name.
inline std::filesystem::path scratch_file(const std::string& name) { return scratch_dir() / name; }

/// True when DISPLAY names an X display (the suite runs under xvfb-run; VTK needs one).
inline bool has_display() {
    const char* d = std::getenv("DISPLAY");
    return d != nullptr && *d != '\0';
}

}  // namespace radbake_test

/// Skips the running test when there is no X display (the viewer's tests need one).
#define REQUIRE_DISPLAY()             \
    if (!radbake_test::has_display()) \
    GTEST_SKIP() << "needs an X display (the suite runs under xvfb-run -a)"
