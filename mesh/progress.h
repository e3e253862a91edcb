#pragma once
// How long-running work reports progress, shared by every layer (namespace radbake); only
// tools/ draws bars.
#include <chrono>
#include <cstdint>
#include <functional>
#include <string_view>

namespace radbake {

/// Progress report from long-running library work: `phase` names the work ("form factors"),
/// `done` of `total` units (rays, samples, patches) are finished. Libraries call it from the
/// thread that started the work, never concurrently; an empty function means "no report".
using ProgressFn =
    std::function<void(std::string_view phase, std::uint64_t done, std::uint64_t total)>;

/// Wall-clock seconds from `start` to now, as phases time themselves for reports.
inline double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace radbake
