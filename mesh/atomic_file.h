#pragma once
#include <filesystem>
#include <functional>

namespace radbake {

/// Writes `target` all at once or not at all: `write` fills a temporary file beside it (same
/// folder, so the final rename is atomic), which is renamed to `target` when `write` returns.
/// If `write` throws, the temporary is removed and the exception goes on; `target` is untouched.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& temporary)>& write);

}  // namespace radbake
