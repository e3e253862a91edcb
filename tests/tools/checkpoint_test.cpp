// Checkpoints and the bake folder's lock, end to end on a small bake: a bake killed (SIGKILL) at
// moments of every phase and resumed gives the same bake.bin bytes as one never interrupted; a
// checkpoint of other options or another scene is refused; two bakes never share a folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "cli.h"
#include "killed_bake.h"

namespace {

namespace fs = std::filesystem;
using radbake_test::file_bytes;
using radbake_test::run_radbake;
using radbake_test::scratch_dir;
using radbake_test::start_radbake;

const std::string k_scene = std::string(RADBAKE_DATA_DIR) + "/cornell-box/scene.json";
// Small and quick: 3 batches of rows and about 10 sweeps; every batch and sweep is checkpointed.
const std::vector<std::string> k_bake = {"bake", k_scene,  "--patches", "700", "--rays-per-patch",
                                         "64",   "--quiet"};

std::vector<std::string> bake_into(const std::string& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = k_bake;
    args.insert(args.end(), {"-o", out});
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
}

std::string joined(const std::vector<std::string>& args) {
    std::string s;
    for (const std::string& a : args) s += "'" + a + "' ";
    return s;
}

/// Entries of `dir` whose names start with "." or that are the checkpoint folder.
std::vector<std::string> leftovers(const fs::path& dir) {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (name[0] == '.' || name == "checkpoint") found.push_back(name);
    }
    return found;
}

/// `err` without the warning of a resumed bake that a killed bake left its lock behind.
std::string without_stale_lock(const std::string& err) {
    std::string kept;
    std::size_t begin = 0;
    while (begin < err.size()) {
        std::size_t end = err.find('\n', begin);
        end = end == std::string::npos ? err.size() : end + 1;
        const std::string line = err.substr(begin, end - begin);
        if (line.find("warning: bake/.bake.lock: taking over the lock of process") ==
            std::string::npos)
            kept += line;
        begin = end;
    }
    return kept;
}

/// The uninterrupted bake's bake.bin (made once per test program run, in its own folder).
const std::string& reference_bin() {
    static const std::string bytes = [] {
        const auto r = run_radbake(joined(bake_into("reference", {"--checkpoint-interval", "0"})));
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return file_bytes(scratch_dir() / "reference" / "bake.bin");
    }();
    return bytes;
}

/// Kills a bake at each event of `stops` in turn (each resumed run stops at the next), then
/// resumes it to the end; returns the final bake.bin.
std::string killed_and_resumed(const std::vector<std::string>& stops) {
    const fs::path out = scratch_dir() / "bake";
    fs::remove_all(out);
    for (std::size_t i = 0; i < stops.size(); ++i) {
        std::vector<std::string> extra = {"--checkpoint-interval", "1e-9"};
        if (i > 0) extra.push_back("--resume");
        radbake_test::Child c = start_radbake(bake_into("bake", extra), stops[i]);
        if (!c.wait_stopped()) {
            ADD_FAILURE() << "the bake ended before reaching \"" << stops[i]
                          << "\"; log: " << file_bytes(scratch_dir() / ".child-log");
            return "";
        }
        c.kill_now();
    }
    const auto r = run_radbake(joined(bake_into("bake", {"--resume"})));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    // The last bake killed left its lock: taken over with a warning, and nothing else printed.
    EXPECT_NE(r.err, "");
    EXPECT_EQ(without_stale_lock(r.err), "");
    EXPECT_TRUE(leftovers(out).empty()) << leftovers(out).front();
    return file_bytes(out / "bake.bin");
}

class KilledAt : public ::testing::TestWithParam<const char*> {};

TEST_P(KilledAt, ResumesToTheBytesOfAnUninterruptedBake) {
    const std::string& reference = reference_bin();
    ASSERT_GT(reference.size(), 1000u);
    const std::string resumed = killed_and_resumed({GetParam()});
    EXPECT_TRUE(resumed == reference) << "bake.bin differs after a kill at " << GetParam();
}

INSTANTIATE_TEST_SUITE_P(EveryPhase, KilledAt,
                         ::testing::Values("form factor rows@2", "form factors checkpoint@1",
                                           "form factors done", "solve sweep@1", "solve sweep@4",
                                           "solve checkpoint@3", "solve done", "staged baked.ply",
                                           "staged bake.bin", "commit", "renamed baked.glb"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                             std::string name;
                             for (const char* p = info.param; *p; ++p)
                                 name += std::isalnum(static_cast<unsigned char>(*p)) ? *p : '_';
                             return name;
                         });

TEST(Checkpoint, ResumesAfterKillsInTheSecondPass) {
    // Contrast refinement solves twice; after a kill at the end of the first pass's form
    // factors (or its solve), the resumed run's first rows (or sweeps) are the second pass's.
    const std::string& reference = reference_bin();
    EXPECT_TRUE(killed_and_resumed({"form factors done", "form factor rows@1"}) == reference);
    EXPECT_TRUE(killed_and_resumed({"solve done", "solve sweep@2"}) == reference);
    EXPECT_TRUE(killed_and_resumed({"form factors done@2"}) == reference);
    EXPECT_TRUE(killed_and_resumed({"solve done@2"}) == reference);
}

TEST(Checkpoint, ResumesAfterOneKillInEachPhase) {
    const std::string& reference = reference_bin();
    EXPECT_TRUE(killed_and_resumed({"form factor rows@2", "solve sweep@3", "staged bake.json"}) ==
                reference);
}

TEST(Checkpoint, TheResumedRunReusesTheRowsDone) {
    fs::remove_all(scratch_dir() / "bake");
    radbake_test::Child c =
        start_radbake(bake_into("bake", {"--checkpoint-interval", "1e-9"}), "form factors done@2");
    ASSERT_TRUE(c.wait_stopped());
    c.kill_now();
    std::vector<std::string> args = bake_into("bake", {"--resume"});
    args.erase(std::find(args.begin(), args.end(), "--quiet"));
    const auto r = run_radbake(joined(args));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    // Killed after the form factors of both passes (contrast refinement): every row of both
    // came back.
    EXPECT_NE(r.out.find("form-factor rows were done"), std::string::npos) << r.out;
    const auto at = r.out.find(": ");
    ASSERT_NE(at, std::string::npos);
    const std::string counts = r.out.substr(at + 2, r.out.find(" form-factor") - at - 2);
    const auto of = counts.find(" of ");
    ASSERT_NE(of, std::string::npos) << r.out;
    EXPECT_EQ(counts.substr(0, of), counts.substr(of + 4)) << r.out;
}

TEST(Checkpoint, OtherOptionsOrAnotherSceneAreRefused) {
    fs::remove_all(scratch_dir() / "bake");
    radbake_test::Child c =
        start_radbake(bake_into("bake", {"--checkpoint-interval", "1e-9"}), "solve sweep@2");
    ASSERT_TRUE(c.wait_stopped());
    c.kill_now();

    std::vector<std::string> other = bake_into("bake", {"--resume"});
    other[3] = "600";  // --patches
    auto r = run_radbake(joined(other));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(radbake_test::line_count(without_stale_lock(r.err)), 1) << r.err;
    EXPECT_NE(r.err.find("checkpoint: written with other options (patches 700 there, 600 here)"),
              std::string::npos)
        << r.err;

    const fs::path room = radbake_test::write_lit_scene();
    r = run_radbake("bake '" + room.string() + "' -o bake --resume --quiet");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(radbake_test::line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("checkpoint: written for another scene"), std::string::npos) << r.err;

    // The refusals left the checkpoint as it was: the right options still resume it.
    r = run_radbake(joined(bake_into("bake", {"--resume"})));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(file_bytes(scratch_dir() / "bake" / "bake.bin") == reference_bin());
}

TEST(Checkpoint, ResumeOfTheHierarchicalMethodIsRefused) {
    const auto r = run_radbake("bake '" + k_scene + "' --method hierarchical --resume -o h");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(radbake_test::line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--resume works with --method flat only"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(scratch_dir() / "h"));
}

TEST(Checkpoint, ResumeWithoutACheckpointWarnsAndBakes) {
    fs::remove_all(scratch_dir() / "bake");
    const auto r = run_radbake(joined(bake_into("bake", {"--resume"})));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("warning: --resume: no checkpoint in bake; baking from the start"),
              std::string::npos)
        << r.err;
    EXPECT_TRUE(file_bytes(scratch_dir() / "bake" / "bake.bin") == reference_bin());
}

TEST(BakeLock, ASecondBakeIntoTheFolderRefusesAndTheFirstCompletes) {
    fs::remove_all(scratch_dir() / "bake");
    radbake_test::Child first = start_radbake(bake_into("bake"), "form factor rows@1", ".first");
    ASSERT_TRUE(first.wait_stopped());  // it holds the lock, mid-bake
    const auto r = run_radbake(joined(bake_into("bake")));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(radbake_test::line_count(r.err), 1) << r.err;
    EXPECT_NE(
        r.err.find("bake/.bake.lock: bake is being baked by process " + std::to_string(first.pid)),
        std::string::npos)
        << r.err;
    EXPECT_EQ(first.resume_and_wait(), 0) << file_bytes(scratch_dir() / ".first");
    EXPECT_TRUE(file_bytes(scratch_dir() / "bake" / "bake.bin") == reference_bin());
    EXPECT_TRUE(leftovers(scratch_dir() / "bake").empty());
}

TEST(BakeLock, AStaleLockIsTakenOverWithAWarning) {
    const fs::path out = scratch_dir() / "bake";
    fs::remove_all(out);
    fs::create_directories(out);
    const pid_t dead = fork();  // a pid that no process has once reaped
    if (dead == 0) _exit(0);
    waitpid(dead, nullptr, 0);
    std::ofstream(out / ".bake.lock") << dead << "\n";
    const auto r = run_radbake(joined(bake_into("bake")));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("warning: bake/.bake.lock: taking over the lock of process " +
                         std::to_string(dead) + ", which is no longer running"),
              std::string::npos)
        << r.err;
    EXPECT_TRUE(leftovers(out).empty());
}

}  // namespace
