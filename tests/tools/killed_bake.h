#pragma once
// Runs `radbake bake` so that it stops itself at a named moment (RADBAKE_TEST_STOP_AT, the bake
// command's test-only hook, docs/bake-format.md "Testing hook"), then kills it with SIGKILL, as a
// crash or `kill -9` would: the tests of checkpoints and of the bake folder's lock.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scratch.h"

namespace radbake_test {

/// A radbake process started in the scratch folder.
struct Child {
    pid_t pid = -1;
    /// Waits until it stops or exits: true when it stopped (it reached the event).
    bool wait_stopped() {
        int status = 0;
        while (waitpid(pid, &status, WUNTRACED) < 0) {
            if (errno != EINTR) return false;
        }
        m_exited = !WIFSTOPPED(status);
        if (m_exited) m_status = status;
        return WIFSTOPPED(status);
    }
    /// SIGKILL and reap.
    void kill_now() {
        ::kill(pid, SIGKILL);
        int status = 0;
        waitpid(pid, &status, 0);
    }
    /// SIGCONT, then waits for the exit code (-1 when a signal ended it).
    int resume_and_wait() {
        ::kill(pid, SIGCONT);
        return wait_exit();
    }
    int wait_exit() {
        int status = m_status;
        if (!m_exited) waitpid(pid, &status, 0);
        m_exited = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }

private:
    bool m_exited = false;
    int m_status = 0;
};

/// Starts `radbake ARGS...` in the scratch folder with RADBAKE_TEST_STOP_AT=`stop_at` (none when
/// empty); its output goes to `log` in the scratch folder.
inline Child start_radbake(const std::vector<std::string>& args, const std::string& stop_at,
                           const std::string& log = ".child-log") {
    const std::filesystem::path dir = scratch_dir();
    const std::string log_path = (dir / log).string();
    Child c;
    c.pid = fork();
    if (c.pid == 0) {
        if (chdir(dir.c_str()) != 0) _exit(127);
        if (!stop_at.empty()) setenv("RADBAKE_TEST_STOP_AT", stop_at.c_str(), 1);
        if (!freopen(log_path.c_str(), "w", stdout) || !freopen(log_path.c_str(), "a", stderr))
            _exit(127);
        std::vector<char*> argv;
        argv.push_back(const_cast<char*>(RADBAKE_BINARY));
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execv(RADBAKE_BINARY, argv.data());
        _exit(127);
    }
    return c;
}

inline std::string file_bytes(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace radbake_test
