#include "radiosity/bake_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <string_view>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"

namespace radbake::radiosity {
namespace {

namespace fs = std::filesystem;

constexpr const char* k_journal_magic = "radbake-commit 1";

struct Journal {
    std::string staging;  ///< folder name inside the bake folder
    std::vector<std::string> files;
};

/// The journal of `dir`, if there is a complete one (it is written atomically, so a journal
/// that exists is whole; one of another format is ignored).
std::optional<Journal> read_journal(const fs::path& dir) {
    std::ifstream in(dir / k_commit_journal_name);
    if (!in) return std::nullopt;
    std::string line;
    if (!std::getline(in, line) || line != k_journal_magic) return std::nullopt;
    Journal j;
    if (!std::getline(in, line) || line.rfind("staging ", 0) != 0) return std::nullopt;
    j.staging = line.substr(8);
    if (j.staging.rfind(k_staging_prefix, 0) != 0 || j.staging.find('/') != std::string::npos)
        return std::nullopt;
    while (std::getline(in, line)) {
        if (line.rfind("file ", 0) != 0) return std::nullopt;
        std::string name = line.substr(5);
        if (name.empty() || name.find('/') != std::string::npos || name[0] == '.')
            return std::nullopt;
        j.files.push_back(std::move(name));
    }
    return j;
}

void rename_or_throw(const fs::path& from, const fs::path& to) {
    std::error_code ec;
    fs::rename(from, to, ec);
    if (ec) throw InputError(to.string() + ": cannot write (" + ec.message() + ")");
}

/// The renames after the commit point; files already moved are skipped, so it can run again.
void finish_commit(const fs::path& dir, const Journal& j, const BakeEventFn& event) {
    const fs::path staging = dir / j.staging;
    for (const std::string& name : j.files) {
        std::error_code ec;
        if (!fs::exists(staging / name, ec)) continue;
        rename_or_throw(staging / name, dir / name);
        if (event) event("renamed " + name);
    }
    sync_to_disk(dir);
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    fs::remove(dir / k_commit_journal_name, ignored);
}

/// Takes `word` off the front of `rest` when it starts with it.
bool take(std::string_view& rest, std::string_view word) {
    if (rest.substr(0, word.size()) != word) return false;
    rest.remove_prefix(word.size());
    return true;
}

/// Takes one or more decimal digits off the front of `rest`.
bool take_digits(std::string_view& rest) {
    std::size_t n = 0;
    while (n < rest.size() && rest[n] >= '0' && rest[n] <= '9') ++n;
    rest.remove_prefix(n);
    return n > 0;
}

/// Temporaries write_atomically leaves when a bake of an older radbake was killed in a write:
/// the whole name is .STEM.tmpPID-N.EXT, STEM one of bake, radiosity and baked, PID and N
/// decimal, EXT one of bin, json, vtp, ply and glb.
bool is_old_temporary(std::string_view name) {
    const auto take_one_of = [&](std::initializer_list<std::string_view> words) {
        for (const std::string_view w : words) {
            if (take(name, w)) return true;
        }
        return false;
    };
    return take(name, ".") && take_one_of({"bake.", "radiosity.", "baked."}) && take(name, "tmp") &&
           take_digits(name) && take(name, "-") && take_digits(name) && take(name, ".") &&
           take_one_of({"bin", "json", "vtp", "ply", "glb"}) && name.empty();
}

}  // namespace

void recover_bake_folder(const fs::path& dir) {
    if (const std::optional<Journal> j = read_journal(dir)) finish_commit(dir, *j, {});
    std::error_code ec;
    std::error_code ignored;
    fs::remove(dir / k_commit_journal_name, ignored);  // one of another format
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        if (name.rfind(k_staging_prefix, 0) == 0 || is_old_temporary(name)) {
            fs::remove_all(e.path(), ignored);
        }
    }
}

void commit_bake_files(const fs::path& dir, const std::vector<BakeFileWriter>& files,
                       const BakeEventFn& event) {
    if (!fs::is_directory(dir)) throw InputError(dir.string() + ": output folder does not exist");
    for (const BakeFileWriter& f : files) {
        std::error_code ec;
        const fs::file_status status = fs::symlink_status(dir / f.name, ec);
        if (!ec && fs::exists(status) && !fs::is_regular_file(status)) {
            throw InputError((dir / f.name).string() + ": exists and is " +
                             (fs::is_directory(status) ? "a folder" : "not a regular file") +
                             "; not replacing it");
        }
    }
    const std::string staging_name = k_staging_prefix + std::to_string(::getpid());
    const fs::path staging = dir / staging_name;
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    std::error_code ec;
    fs::create_directory(staging, ec);
    if (ec) throw InputError(staging.string() + ": cannot write (" + ec.message() + ")");
    try {
        for (const BakeFileWriter& f : files) {
            try {
                f.write(staging / f.name);
            } catch (const InputError& e) {
                // Name the file the user asked for, not its staged copy.
                std::string message = e.what();
                const std::string staged = (staging / f.name).string();
                if (const auto at = message.find(staged); at != std::string::npos)
                    message.replace(at, staged.size(), (dir / f.name).string());
                throw InputError(message);
            }
            sync_to_disk(staging / f.name);
            if (event) event("staged " + f.name);
        }
        sync_to_disk(staging);
        Journal j{staging_name, {}};
        std::string text = std::string(k_journal_magic) + "\nstaging " + staging_name + "\n";
        for (const BakeFileWriter& f : files) {
            text += "file " + f.name + "\n";
            j.files.push_back(f.name);
        }
        const fs::path journal = dir / k_commit_journal_name;
        write_atomically(journal, [&](const fs::path& temporary) {
            write_file_bytes(temporary, text, journal);
            sync_to_disk(temporary);
        });
        sync_to_disk(dir);  // the commit point is durable
        if (event) event("commit");
        finish_commit(dir, j, event);
    } catch (...) {
        // Before the commit point the old files are untouched; drop the staged ones. After it a
        // failed rename leaves the journal, and the next bake finishes the commit.
        if (!fs::exists(dir / k_commit_journal_name, ignored)) fs::remove_all(staging, ignored);
        throw;
    }
}

fs::path resolve_bake_file(const fs::path& dir, std::string_view name) {
    if (const std::optional<Journal> j = read_journal(dir)) {
        const fs::path staged = dir / j->staging / name;
        std::error_code ec;
        for (const std::string& f : j->files) {
            if (f == name && fs::exists(staged, ec)) return staged;
        }
    }
    return dir / name;
}

BakeFolderLock::BakeFolderLock(const fs::path& dir) : m_file(dir / k_bake_lock_name) {
    const auto fail = [&](int error) {
        throw InputError(m_file.string() + ": cannot lock the bake folder (" +
                         std::strerror(error) + ")");
    };
    for (int attempt = 0; attempt < 100; ++attempt) {
        const int fd = ::open(m_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
        if (fd < 0) fail(errno);
        if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
            const int error = errno;
            if (error != EWOULDBLOCK) {
                ::close(fd);
                fail(error);
            }
            char buffer[32] = {};
            const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
            ::close(fd);
            const long pid = n > 0 ? std::strtol(buffer, nullptr, 10) : 0;
            throw InputError(m_file.string() + ": " + dir.string() + " is being baked by " +
                             (pid > 0 ? "process " + std::to_string(pid) : "another process") +
                             "; wait for it to finish or bake into another folder");
        }
        // The holder may have removed the file between our open and flock: then we hold a lock
        // on a file nobody else sees, so try again on the one the path names now.
        struct stat held {};
        struct stat named {};
        if (::fstat(fd, &held) != 0 || ::stat(m_file.c_str(), &named) != 0 ||
            held.st_ino != named.st_ino || held.st_dev != named.st_dev) {
            ::close(fd);
            continue;
        }
        char buffer[32] = {};
        const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
        const long previous = n > 0 ? std::strtol(buffer, nullptr, 10) : 0;
        if (previous > 0 && previous != ::getpid()) m_stale_owner = previous;
        const std::string pid = std::to_string(::getpid()) + "\n";
        if (::ftruncate(fd, 0) != 0 ||
            ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
            const int error = errno;
            ::close(fd);
            fail(error);
        }
        m_fd = fd;
        return;
    }
    fail(EAGAIN);
}

BakeFolderLock::~BakeFolderLock() {
    if (m_fd < 0) return;
    // Unlink while still holding the lock, so a waiting process never takes a removed file.
    ::unlink(m_file.c_str());
    ::close(m_fd);
}

}  // namespace radbake::radiosity
