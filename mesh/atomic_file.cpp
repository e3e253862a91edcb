#include "mesh/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <string>
#include <system_error>

#include "mesh/errors.h"

namespace radbake {

void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& temporary)>& write) {
    namespace fs = std::filesystem;
    static std::atomic<unsigned> counter{0};
    const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(folder)) {
        throw InputError(target.string() + ": output folder " + folder.string() +
                         " does not exist");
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
    std::error_code ec;
    fs::rename(temporary, target, ec);
    if (ec) {
        fs::remove(temporary, ec);
        throw InputError(target.string() + ": cannot write (" + ec.message() + ")");
    }
}

}  // namespace radbake
