#pragma once
// Line and scatter plots drawn with VTK's charts, offscreen, to PNG (convergence and error plots).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "radiosity/solvers.h"

namespace radbake::tools {

/// One curve: points (x[i], y[i]) joined by a line, or drawn as markers only.
struct PlotSeries {
    std::string label;  ///< shown in the legend
    std::vector<double> x, y;
    bool markers_only = false;
};

struct PlotOptions {
    std::string title, x_label, y_label;
    /// Logarithmic axes; points with a value <= 0 (or not finite) on a log axis are left out.
    bool log_x = false, log_y = false;
    int width = 800, height = 500;  ///< pixels
    /// 8-bit sRGB colours of the series in order, repeating (e.g. red, green and blue for the
    /// three channels' curves); empty: the Tableau 10 palette.
    std::vector<std::array<std::uint8_t, 3>> palette;
};

/// Draws `series` (each x and y the same length; colours from `options.palette` in order) with a
/// legend, axis titles and the title, and writes `png` atomically.
/// Needs an X display (Debian's VTK renders through X11 only): without one, or on mismatched
/// series, a bad size or a missing output folder, throws radbake::InputError.
void write_plot(const std::vector<PlotSeries>& series, const PlotOptions& options,
                const std::filesystem::path& png);

/// The radiosity solver's relative residual, log scale, one curve per channel in its own colour
/// (red, green, blue): against iteration to `png`, and against solver time to
/// residual_time_plot_path(png) (`convergence.png` -> `convergence-time.png`). Same requirements
/// as write_plot.
std::filesystem::path residual_time_plot_path(const std::filesystem::path& png);
void write_residual_plot(const std::vector<radiosity::ResidualSample>& history,
                         std::string_view solver_name, const std::filesystem::path& png);

}  // namespace radbake::tools
