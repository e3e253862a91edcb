#include "tools/cli_support.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <system_error>

#include "mesh/errors.h"

namespace radbake::tools {

namespace fs = std::filesystem;

void add_common_options(CLI::App& app, CommonOptions& common) {
    app.add_flag("-q,--quiet", common.quiet,
                 "No progress bars or summaries (warnings and errors still print)");
    app.add_option("--threads", common.threads, "Worker threads (0: all cores)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--max-memory", common.max_memory_gb,
                   "Largest memory (GB) a bake or render may plan; larger plans exit 2 before "
                   "they start (default: 80% of physical memory)")
        ->type_name("GB")
        ->check(CLI::PositiveNumber);
}

void print_warnings(const mesh::Scene& scene) {
    for (const std::string& w : scene.warnings) {
        std::fprintf(stderr, "radbake: warning: %s\n", w.c_str());
    }
}

namespace {

// What kind of thing `path` is when it exists and is not a regular file, else "".
std::string not_a_file(const fs::path& path) {
    std::error_code ec;
    const fs::file_status s = fs::status(path, ec);
    if (ec || !fs::exists(s) || fs::is_regular_file(s)) return {};
    if (fs::is_directory(s)) return "a folder";
    if (fs::is_fifo(s)) return "a FIFO";
    if (fs::is_character_file(s) || fs::is_block_file(s)) return "a device";
    if (fs::is_socket(s)) return "a socket";
    return "not a regular file";
}

}  // namespace

void check_output_file(const fs::path& path, const std::string& option,
                       const std::string& extension) {
    if (path.empty()) return;
    if (!extension.empty() && path.extension() != extension) {
        throw InputError(option + ": " + path.string() + " must end in " + extension);
    }
    if (const std::string kind = not_a_file(path); !kind.empty()) {
        throw InputError(option + ": " + path.string() + " is " + kind +
                         "; give the name of a file to write");
    }
    const fs::path folder = path.has_parent_path() ? path.parent_path() : ".";
    if (!fs::is_directory(folder)) {
        throw InputError(option + ": " + path.string() + ": folder " + folder.string() +
                         " does not exist");
    }
}

void make_output_folder(const fs::path& folder, const std::string& option) {
    std::error_code ec;
    if (fs::exists(folder, ec) && !fs::is_directory(folder, ec)) {
        throw InputError(option + " " + folder.string() + ": exists and is not a folder");
    }
    fs::create_directories(folder, ec);
    if (!fs::is_directory(folder)) {
        throw InputError(option + " " + folder.string() + ": cannot create the output folder" +
                         (ec ? " (" + ec.message() + ")" : std::string()));
    }
}

std::uint64_t physical_memory_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page_size = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || page_size <= 0) return 0;
    return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size);
}

std::uint64_t memory_limit_bytes(const CommonOptions& common) {
    if (common.max_memory_gb) {
        const double bytes = *common.max_memory_gb * 1e9;
        return bytes >= 1.8e19 ? UINT64_MAX : static_cast<std::uint64_t>(bytes);
    }
    const std::uint64_t physical = physical_memory_bytes();
    return physical == 0 ? UINT64_MAX : physical / 5 * 4;
}

void check_memory_plan(std::uint64_t estimate_bytes, const std::string& what,
                       const CommonOptions& common) {
    const std::uint64_t limit = memory_limit_bytes(common);
    if (estimate_bytes <= limit) return;
    char line[256];
    std::snprintf(line, sizeof line,
                  "%s needs at least %.3g GB, more than the limit of %.3g GB (--max-memory%s)",
                  what.c_str(), static_cast<double>(estimate_bytes) / 1e9,
                  static_cast<double>(limit) / 1e9,
                  common.max_memory_gb ? "" : ", default 80% of physical memory");
    throw InputError(line);
}

}  // namespace radbake::tools
