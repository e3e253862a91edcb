#include "mesh/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include "mesh/errors.h"

namespace radbake {

namespace fs = std::filesystem;

void write_atomically(const fs::path& target,
                      const std::function<void(const fs::path& temporary)>& write) {
    static std::atomic<unsigned> counter{0};
    const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(folder)) {
        throw InputError(target.string() + ": output folder " + folder.string() +
                         " does not exist");
    }
    std::error_code ec;
    const fs::file_status status = fs::status(target, ec);
    if (!ec && fs::exists(status) && !fs::is_regular_file(status)) {
        throw InputError(target.string() + ": exists and is " +
                         (fs::is_directory(status) ? "a folder" : "not a regular file") +
                         "; not replacing it");
    }
    // Keep the extension last: some writers (VTK, OpenEXR) choose behaviour by it.
    std::string name = ".";
    name += target.stem().string();
    name += ".tmp" + std::to_string(getpid()) + "-" + std::to_string(counter++);
    name += target.extension().string();
    const fs::path temporary = folder / name;
    try {
        write(temporary);
    } catch (...) {
        std::error_code ignored;
        fs::remove(temporary, ignored);
        throw;
    }
    fs::rename(temporary, target, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(temporary, ignored);
        throw InputError(target.string() + ": cannot write (" + ec.message() + ")");
    }
}

void write_file_bytes(const fs::path& file, std::string_view bytes, const fs::path& name) {
    const auto fail = [&](int error) {
        throw InputError(name.string() + ": cannot write (" + std::strerror(error) + ")");
    };
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) fail(errno);
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int error = n < 0 ? errno : ENOSPC;
            ::close(fd);
            fail(error);
        }
        done += static_cast<std::size_t>(n);
    }
    if (::close(fd) != 0) fail(errno);
}

void sync_to_disk(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || ::fsync(fd) != 0) {
        const int error = errno;
        if (fd >= 0) ::close(fd);
        throw InputError(path.string() + ": cannot write (" + std::strerror(error) + ")");
    }
    ::close(fd);
}

}  // namespace radbake
