#pragma once
// A bake folder as one unit: its files are replaced together (a staging folder and a commit
// journal, rolled forward after a kill), and one bake at a time writes it (a lock file holding
// the owner's pid). docs/bake-format.md, "Replacing a bake", describes the protocol.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace radbake::radiosity {

/// Called with the name of each step of a bake as it passes it ("staged bake.bin", "commit",
/// ...), for tests that stop a bake at a chosen moment; empty: nothing is called.
using BakeEventFn = std::function<void(std::string_view event)>;

inline constexpr const char* k_bake_lock_name = ".bake.lock";
inline constexpr const char* k_commit_journal_name = ".bake-commit";
inline constexpr const char* k_staging_prefix = ".bake-staging-";

/// One file of a bake: its name in the folder and the writer that fills a given path with it.
struct BakeFileWriter {
    std::string name;
    std::function<void(const std::filesystem::path& file)> write;
};

/// Replaces the files `files` of folder `dir` all together: each is written into a staging
/// folder inside `dir` and flushed to disk, then a journal naming them is written atomically
/// (the commit point), then each is renamed into place and the staging folder and journal are
/// removed. A kill before the commit point leaves the old files; after it, readers already see
/// the new ones (resolve_bake_file) and the next recover_bake_folder finishes the renames.
/// Throws InputError naming the file on any failure, leaving the old files in place.
void commit_bake_files(const std::filesystem::path& dir, const std::vector<BakeFileWriter>& files,
                       const BakeEventFn& event = {});

/// Finishes a commit that a kill interrupted (journal present) and removes staging folders of
/// commits that never reached their commit point and temporaries of older radbake versions.
/// Call only while holding the folder's BakeFolderLock.
void recover_bake_folder(const std::filesystem::path& dir);

/// The path a reader opens for file `name` of bake folder `dir`: the staged copy while a commit
/// is in progress or was interrupted after its commit point, else dir / name.
std::filesystem::path resolve_bake_file(const std::filesystem::path& dir, std::string_view name);

/// Exclusive right to write bake folder `dir`, held until destruction: DIR/.bake.lock holds the
/// owner's pid and an flock(2) lock that the kernel drops when the owner dies, so a lock left by
/// a killed bake is stale and taken over.
class BakeFolderLock {
public:
    /// Throws InputError "DIR/.bake.lock: DIR is being baked by process PID ..." when another
    /// live process holds it.
    explicit BakeFolderLock(const std::filesystem::path& dir);
    ~BakeFolderLock();
    BakeFolderLock(const BakeFolderLock&) = delete;
    BakeFolderLock& operator=(const BakeFolderLock&) = delete;

    const std::filesystem::path& file() const { return m_file; }
    /// The pid of a dead owner whose lock was taken over, if any.
    std::optional<long> stale_owner() const { return m_stale_owner; }

private:
    std::filesystem::path m_file;
    int m_fd = -1;
    std::optional<long> m_stale_owner;
};

}  // namespace radbake::radiosity
