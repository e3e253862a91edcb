// The acceptance case for resumable bakes (issue 13, section 4): a 40,000-patch bake of
// the Cornell box with a checkpoint every second, killed with SIGKILL during the form factors,
// then (resumed) during the solve, then (resumed) while writing its files, and resumed to the
// end, gives the same bake.bin bytes as a bake never interrupted. The kill points are events of
// the bake (RADBAKE_TEST_STOP_AT, docs/bake-format.md "Testing hook"), not times.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "cli.h"
#include "killed_bake.h"

namespace {

namespace fs = std::filesystem;
using radbake_test::file_bytes;
using radbake_test::scratch_dir;
using radbake_test::start_radbake;

const std::string k_scene = std::string(RADBAKE_DATA_DIR) + "/cornell-box/scene.json";

std::vector<std::string> bake_into(const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {"bake", k_scene, "--patches", "40000", "--checkpoint-interval",
                                     "1",    "-o",    out,         "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
}

int bake_to_end(const std::vector<std::string>& args) {
    radbake_test::Child c = start_radbake(args, "");
    if (c.wait_stopped()) return -2;  // nothing stops it
    return c.wait_exit();
}

TEST(CheckpointSlow, ACornellBoxBakeKilledInEachPhaseResumesToTheSameBytes) {
    ASSERT_EQ(bake_to_end(bake_into("reference", {})), 0)
        << file_bytes(scratch_dir() / ".child-log");
    const std::string reference = file_bytes(scratch_dir() / "reference" / "bake.bin");
    ASSERT_GT(reference.size(), 40000u * 76);  // at least a patch record per patch

    // 40,000 patches cut to 40,001: 80,002 rows in 157 batches of 512, 11 sweeps.
    const std::vector<std::string> stops = {"form factor rows@80", "solve sweep@6",
                                            "staged baked.glb"};
    for (std::size_t i = 0; i < stops.size(); ++i) {
        SCOPED_TRACE("killed at " + stops[i]);
        radbake_test::Child c =
            start_radbake(bake_into("bake", i == 0 ? std::vector<std::string>{}
                                                   : std::vector<std::string>{"--resume"}),
                          stops[i]);
        ASSERT_TRUE(c.wait_stopped()) << file_bytes(scratch_dir() / ".child-log");
        c.kill_now();
        EXPECT_TRUE(fs::exists(scratch_dir() / "bake" / "checkpoint" / "state.txt"));
    }
    EXPECT_EQ(bake_to_end(bake_into("bake", {"--resume"})), 0)
        << file_bytes(scratch_dir() / ".child-log");
    EXPECT_TRUE(file_bytes(scratch_dir() / "bake" / "bake.bin") == reference)
        << "the resumed bake's bake.bin differs from the uninterrupted one";
    EXPECT_FALSE(fs::exists(scratch_dir() / "bake" / "checkpoint"));
}

}  // namespace
