#pragma once
// Runs the real radbake binary (RADBAKE_BINARY) for end-to-end tests of a subcommand.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace radbake_test {

struct RadbakeRun {
    int exit_code = -1;  ///< -1 when the process did not exit normally
    std::string output;  ///< stdout and stderr together
};

/// `radbake ARGUMENTS` through the shell (quote paths yourself), stderr merged into stdout.
inline RadbakeRun run_radbake(const std::string& arguments) {
    const std::string command = std::string(RADBAKE_BINARY) + " " + arguments + " 2>&1";
    RadbakeRun run;
    std::FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return run;
    std::array<char, 4096> buffer;
    std::size_t n;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
        run.output.append(buffer.data(), n);
    }
    const int status = pclose(pipe);
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return run;
}

}  // namespace radbake_test
