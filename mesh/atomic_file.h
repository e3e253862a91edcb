#pragma once
// Writing a file all at once or not at all, shared by every layer (namespace radbake).
#include <filesystem>
#include <functional>
#include <string_view>

namespace radbake {

/// Writes `target` all at once or not at all: `write` fills a temporary file beside it (same
/// folder, so the final rename is atomic), which is renamed to `target` when `write` returns.
/// If `write` throws, the temporary is removed and the exception goes on; `target` is untouched.
/// Throws InputError, before calling `write`, when the folder is missing or `target` exists and
/// is not a regular file (a folder, FIFO, device or socket is never replaced).
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& temporary)>& write);

/// Writes `bytes` to `file` (created or truncated) and closes it, checking every call. Throws
/// InputError "`name`: cannot write (<the system's reason>)" on failure, e.g. a full disk.
void write_file_bytes(const std::filesystem::path& file, std::string_view bytes,
                      const std::filesystem::path& name);

/// fsync(2) of a file or folder (a folder: its entries, so that renames in it are durable).
/// Throws InputError "`path`: cannot write (<reason>)" on failure.
void sync_to_disk(const std::filesystem::path& path);

}  // namespace radbake
