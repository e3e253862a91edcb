#pragma once
#include <chrono>
#include <cstdint>
#include <string>

#include "mesh/progress.h"

namespace radbake::tools {

/// A one-line progress bar on stderr: phase, percent, rate and ETA. It draws only when stderr is
/// a terminal, the user did not ask for --quiet and CI is not set, so logs stay clean.
class ProgressBar {
public:
    /// `unit` names what is counted ("samples", "rays").
    ProgressBar(bool quiet, std::string unit);
    ~ProgressBar();
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    /// The callback to hand to a library function.
    ProgressFn callback();
    /// Ends the current line, if one was drawn.
    void finish();
    bool enabled() const { return m_enabled; }

private:
    void update(std::string_view phase, std::uint64_t done, std::uint64_t total);

    bool m_enabled;
    std::string m_unit;
    std::string m_phase;
    std::chrono::steady_clock::time_point m_start;
    std::chrono::steady_clock::time_point m_last_draw;
    bool m_drawn = false;
};

/// True when progress may be drawn: stderr is a terminal and CI is not set.
bool progress_allowed();

}  // namespace radbake::tools
