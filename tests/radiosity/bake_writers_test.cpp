// The bake's writers on a full disk: each must fail with one line naming its file and the
// system's reason, and leave neither the file nor a temporary. The disk is "full" by the
// file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored: writes past it fail with EFBIG), set in a
// child process so that the test program itself keeps writing.
#include "radiosity/bake_writers.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <functional>
#include <string>

#include "mesh/errors.h"
#include "mesh/input_files.h"
#include "radiosity/bake_file.h"
#include "radiosity/bake_fixtures.h"

namespace radbake::radiosity {
namespace {

namespace fs = std::filesystem;

// Runs `write` in a child limited to `limit` bytes per file; returns the InputError's message,
// or "no error" / "other exception".
std::string message_on_full_disk(const std::function<void()>& write, rlim_t limit) {
    int pipe_fds[2];
    if (pipe(pipe_fds) != 0) return "pipe failed";
    const pid_t child = fork();
    if (child == 0) {
        close(pipe_fds[0]);
        std::signal(SIGXFSZ, SIG_IGN);
        const rlimit small{limit, limit};
        setrlimit(RLIMIT_FSIZE, &small);
        std::string message = "no error";
        try {
            write();
        } catch (const InputError& e) {
            message = e.what();
        } catch (...) {
            message = "other exception";
        }
        (void)!::write(pipe_fds[1], message.data(), message.size());
        _exit(0);
    }
    close(pipe_fds[1]);
    std::string message;
    char buffer[512];
    for (ssize_t n; (n = read(pipe_fds[0], buffer, sizeof buffer)) > 0;) message.append(buffer, n);
    close(pipe_fds[0]);
    int status = 0;
    waitpid(child, &status, 0);
    return message;
}

TEST(BakeWriters, AFullDiskFailsEachFileWithItsNameAndLeavesNothing) {
    const Bake bake = one_patch_bake();
    const fs::path dir = radbake_test::scratch_dir();
    struct Writer {
        const char* file;
        void (*write)(const Bake&, const fs::path&);
    };
    for (const Writer& w :
         {Writer{"radiosity.vtp", write_vtp}, Writer{"baked.ply", write_ply},
          Writer{"bake.json", write_bake_json}, Writer{"bake.bin", write_bake_file}}) {
        fs::remove(dir / w.file);
        const std::string message = message_on_full_disk([&] { w.write(bake, dir / w.file); }, 64);
        EXPECT_EQ(
            radbake_test::without_dir(message).rfind(std::string(w.file) + ": cannot write", 0), 0u)
            << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
        EXPECT_FALSE(fs::exists(dir / w.file)) << w.file;
        // Without the limit the same call writes the file: the failure was the disk's.
        w.write(bake, dir / w.file);
        EXPECT_GT(fs::file_size(dir / w.file), 64u) << w.file;
    }
    for (const auto& e : fs::directory_iterator(dir)) {
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    }
}

}  // namespace
}  // namespace radbake::radiosity
