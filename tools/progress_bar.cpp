#include "tools/progress_bar.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace radbake::tools {

bool progress_allowed() {
    const char* ci = std::getenv("CI");
    return isatty(STDERR_FILENO) && !(ci && *ci);
}

ProgressBar::ProgressBar(bool quiet, std::string unit)
    : m_enabled(!quiet && progress_allowed()), m_unit(std::move(unit)) {}

ProgressBar::~ProgressBar() { finish(); }

ProgressFn ProgressBar::callback() {
    if (!m_enabled) return {};
    return [this](std::string_view phase, std::uint64_t done, std::uint64_t total) {
        update(phase, done, total);
    };
}

namespace {
std::string format_rate(double per_second) {
    char buf[32];
    if (per_second >= 1e6) {
        std::snprintf(buf, sizeof buf, "%.2fM", per_second / 1e6);
    } else if (per_second >= 1e3) {
        std::snprintf(buf, sizeof buf, "%.1fk", per_second / 1e3);
    } else {
        std::snprintf(buf, sizeof buf, "%.1f", per_second);
    }
    return buf;
}
}  // namespace

void ProgressBar::update(std::string_view phase, std::uint64_t done, std::uint64_t total) {
    using namespace std::chrono;
    const auto now = steady_clock::now();
    if (phase != m_phase) {
        if (m_drawn) std::fputc('\n', stderr);
        m_phase = std::string(phase);
        m_start = now;
        m_drawn = false;
    } else if (done < total && now - m_last_draw < milliseconds(100)) {
        return;  // redraw at most ten times a second
    }
    m_last_draw = now;
    const double fraction = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
    const double elapsed = duration<double>(now - m_start).count();
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    constexpr int k_width = 30;
    const int filled = static_cast<int>(fraction * k_width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(k_width, '-');
    std::fprintf(stderr, "\r%-14s [%s] %5.1f%%  %s %s/s  ETA %.0fs   ", m_phase.c_str(),
                 bar.c_str(), 100.0 * fraction, format_rate(rate).c_str(), m_unit.c_str(), eta);
    std::fflush(stderr);
    m_drawn = true;
}

void ProgressBar::finish() {
    if (m_drawn) {
        std::fputc('\n', stderr);
        std::fflush(stderr);
    }
    m_drawn = false;
    m_phase.clear();
}

}  // namespace radbake::tools
