// write_atomically and write_file_bytes: an output is complete or absent, nothing that is not a
// regular file is replaced, and a failed write says the system's reason.
#include "mesh/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "mesh/input_files.h"

namespace radbake {
namespace {

namespace fs = std::filesystem;
using radbake_test::input_error;
using radbake_test::scratch_dir;
using radbake_test::without_dir;

int files_in(const fs::path& dir) {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
    return n;
}

TEST(AtomicFile, WritesCompleteFilesAndReplacesRegularOnes) {
    const fs::path target = scratch_dir() / "out.txt";
    for (const char* text : {"first", "second"}) {
        write_atomically(target, [&](const fs::path& temporary) {
            EXPECT_NE(temporary, target);
            EXPECT_EQ(temporary.parent_path(), target.parent_path());
            write_file_bytes(temporary, text, target);
        });
        EXPECT_EQ(radbake_test::read_text(target), text);
    }
    EXPECT_EQ(files_in(scratch_dir()), 1);
}

TEST(AtomicFile, FoldersFifosAndDevicesAreNeverReplaced) {
    fs::create_directories(scratch_dir() / "folder.png");
    fs::remove(scratch_dir() / "fifo.png");  // from an earlier run
    ASSERT_EQ(mkfifo((scratch_dir() / "fifo.png").c_str(), 0600), 0);
    bool called = false;
    const auto write = [&](const fs::path&) { called = true; };
    EXPECT_EQ(
        without_dir(input_error([&] { write_atomically(scratch_dir() / "folder.png", write); })),
        "folder.png: exists and is a folder; not replacing it");
    EXPECT_EQ(
        without_dir(input_error([&] { write_atomically(scratch_dir() / "fifo.png", write); })),
        "fifo.png: exists and is not a regular file; not replacing it");
    EXPECT_EQ(input_error([&] { write_atomically("/dev/null", write); }),
              "/dev/null: exists and is not a regular file; not replacing it");
    EXPECT_FALSE(called);
    EXPECT_TRUE(fs::is_fifo(scratch_dir() / "fifo.png"));
}

TEST(AtomicFile, AFailedWriteGivesTheSystemsReasonAndLeavesNothing) {
    // /dev/full accepts open() and fails every write with ENOSPC: a full disk.
    EXPECT_EQ(input_error([] { write_file_bytes("/dev/full", "bytes", "out.bin"); }),
              "out.bin: cannot write (No space left on device)");
    const fs::path target = scratch_dir() / "out.bin";
    EXPECT_EQ(without_dir(input_error([&] {
                  write_atomically(target, [&](const fs::path& temporary) {
                      write_file_bytes(temporary, "partial", target);
                      write_file_bytes("/dev/full", "bytes", target);
                  });
              })),
              "out.bin: cannot write (No space left on device)");
    EXPECT_EQ(files_in(scratch_dir()), 0);  // neither the target nor the temporary
    EXPECT_EQ(without_dir(input_error(
                  [] { write_file_bytes(scratch_dir() / "no" / "such" / "folder", "x", "f"); })),
              "f: cannot write (No such file or directory)");
}

}  // namespace
}  // namespace radbake
