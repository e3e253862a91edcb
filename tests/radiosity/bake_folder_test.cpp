// A bake folder is replaced as one unit: a bake killed at each step of its commit leaves the old
// files or the new ones (as readers see them, and after the next bake's recovery), never a mix,
// and nothing of its own behind once recovered. Two bakes never hold the folder's lock at once.
#include "radiosity/bake_folder.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bake_fixtures.h"
#include "mesh/errors.h"
#include "radiosity/bake_file.h"
#include "scratch.h"

namespace radbake::radiosity {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> k_names = {"radiosity.vtp", "baked.ply", "baked.glb", "bake.json",
                                          "bake.bin"};

std::string read_all(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

void write_text(const fs::path& file, const std::string& text) {
    std::ofstream(file, std::ios::binary) << text;
}

std::vector<BakeFileWriter> writers(const std::string& generation) {
    std::vector<BakeFileWriter> w;
    for (const std::string& name : k_names) {
        w.push_back({name, [=](const fs::path& f) { write_text(f, generation + " " + name); }});
    }
    return w;
}

/// The generation ("old" or "new") of every file as seen through `path_of`; "mixed" or
/// "missing" otherwise.
template <class PathOf>
std::string generation(const fs::path& dir, PathOf path_of) {
    std::string seen;
    for (const std::string& name : k_names) {
        const std::string text = read_all(path_of(dir, name));
        const std::string g = text.substr(0, text.find(' '));
        if (g.empty() || text != g + " " + name) return "missing";
        if (seen.empty()) seen = g;
        if (g != seen) return "mixed";
    }
    return seen;
}

/// Entries of `dir` whose names start with ".".
std::vector<std::string> hidden_entries(const fs::path& dir) {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (name[0] == '.') found.push_back(name);
    }
    return found;
}

/// Runs commit_bake_files of the "new" files in a child process that dies (_exit, no cleanup:
/// as kill -9 would) at its `stop_at`-th event; returns how many events there were in all when
/// it did not stop.
int commit_killed_at(const fs::path& dir, int stop_at) {
    int pipe_fds[2];
    if (pipe(pipe_fds) != 0) return -1;
    const pid_t pid = fork();
    if (pid == 0) {
        int events = 0;
        commit_bake_files(dir, writers("new"), [&](std::string_view) {
            if (events++ == stop_at) _exit(0);
        });
        (void)!write(pipe_fds[1], &events, sizeof events);
        _exit(0);
    }
    close(pipe_fds[1]);
    int events = -1;
    if (read(pipe_fds[0], &events, sizeof events) != sizeof events) events = -1;
    close(pipe_fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    return events;
}

TEST(BakeFolder, AKillAtEveryStepLeavesTheOldBakeOrTheNewOne) {
    const fs::path dir = radbake_test::scratch_dir() / "bake";
    fs::remove_all(dir);
    fs::create_directories(dir);
    commit_bake_files(dir, writers("old"));
    ASSERT_EQ(generation(dir, [](const fs::path& d, const std::string& n) { return d / n; }),
              "old");
    const int events = commit_killed_at(dir, 1000);
    ASSERT_EQ(events, 2 * static_cast<int>(k_names.size()) + 1);  // staged, commit, renamed
    const int commit_event = static_cast<int>(k_names.size());
    for (int stop = 0; stop < events; ++stop) {
        SCOPED_TRACE("killed at event " + std::to_string(stop));
        commit_bake_files(dir, writers("old"));
        ASSERT_EQ(commit_killed_at(dir, stop), -1);  // it died
        const std::string expected = stop < commit_event ? "old" : "new";
        // Readers see one whole bake at once, before any recovery.
        EXPECT_EQ(generation(dir, resolve_bake_file), expected);
        // The next bake's recovery makes the folder itself whole and leaves nothing hidden.
        recover_bake_folder(dir);
        EXPECT_EQ(generation(dir, [](const fs::path& d, const std::string& n) { return d / n; }),
                  expected);
        EXPECT_TRUE(hidden_entries(dir).empty()) << hidden_entries(dir).front();
    }
}

TEST(BakeFolder, AFailedWriterLeavesTheOldFilesAndNoStagingFolder) {
    const fs::path dir = radbake_test::scratch_dir() / "bake";
    fs::remove_all(dir);
    fs::create_directories(dir);
    commit_bake_files(dir, writers("old"));
    std::vector<BakeFileWriter> failing = writers("new");
    failing[3].write = [](const fs::path& f) {
        throw InputError(f.filename().string() + ": cannot write (No space left on device)");
    };
    EXPECT_THROW(commit_bake_files(dir, failing), InputError);
    EXPECT_EQ(generation(dir, [](const fs::path& d, const std::string& n) { return d / n; }),
              "old");
    EXPECT_TRUE(hidden_entries(dir).empty());
}

TEST(BakeFolder, ReadBakeReadsTheNewBakeOfACommitKilledAfterItsCommitPoint) {
    const fs::path dir = radbake_test::scratch_dir() / "bake";
    fs::remove_all(dir);
    fs::create_directories(dir);
    Bake old_bake = one_patch_bake();
    write_bake(old_bake, dir);
    Bake new_bake = one_patch_bake();
    new_bake.radiosity[0] = Rgb(7, 8, 9);
    const pid_t pid = fork();
    if (pid == 0) {
        write_bake(new_bake, dir, [](std::string_view event) {
            if (event == "commit") _exit(0);
        });
        _exit(1);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(fs::exists(dir / k_commit_journal_name));
    EXPECT_FLOAT_EQ(read_bake(dir).radiosity[0][0], 7.0f);
    recover_bake_folder(dir);
    EXPECT_FALSE(fs::exists(dir / k_commit_journal_name));
    EXPECT_FLOAT_EQ(read_bake(dir).radiosity[0][0], 7.0f);
}

TEST(BakeFolder, RecoveryRemovesTemporariesOfOlderVersions) {
    const fs::path dir = radbake_test::scratch_dir() / "bake";
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (const char* name : {".bake.tmp1234-0.bin", ".radiosity.tmp7-12.vtp", ".baked.tmp1-2.glb",
                             ".bake.tmp3-4.json", ".baked.tmp5-6.ply"}) {
        write_text(dir / name, "half");
    }
    // The user's files, some of them nearly such names: all stay.
    std::vector<std::string> kept = {".notes",
                                     ".bake.tmp-1.bin",
                                     ".bake.tmp1-.bin",
                                     ".bake.tmp1-2.bin~",
                                     ".bake.tmp1a-2.bin",
                                     ".other.tmp1-2.bin",
                                     ".bake.tmp1-2.exr",
                                     ".bakes.tmp1-2.bin"};
    for (const std::string& name : kept) write_text(dir / name, "the user's");
    write_text(dir / "x.bake.tmp1-2.bin", "the user's");
    recover_bake_folder(dir);
    std::vector<std::string> left = hidden_entries(dir);
    std::sort(left.begin(), left.end());
    std::sort(kept.begin(), kept.end());
    EXPECT_EQ(left, kept);
    EXPECT_TRUE(fs::exists(dir / "x.bake.tmp1-2.bin"));
}

}  // namespace
}  // namespace radbake::radiosity
