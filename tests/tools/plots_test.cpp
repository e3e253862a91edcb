// write_plot draws real charts: the PNG exists, has the requested size, is not blank, shows the
// series' palette colours on the plot, and bad input is an InputError.
#include "tools/view/plots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "mesh/errors.h"
#include "scratch.h"
#include "view_png.h"

namespace fs = std::filesystem;
using radbake::tools::PlotOptions;
using radbake::tools::PlotSeries;

namespace {

constexpr auto scratch = radbake_test::scratch_file;

// Pixels within `tolerance` (per channel) of `rgb`.
std::size_t count_colour(const radbake::test::Rgb8Image& image, std::array<int, 3> rgb,
                         int tolerance) {
    std::size_t n = 0;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const auto p = image.at(x, y);
            if (std::abs(p[0] - rgb[0]) <= tolerance && std::abs(p[1] - rgb[1]) <= tolerance &&
                std::abs(p[2] - rgb[2]) <= tolerance) {
                ++n;
            }
        }
    }
    return n;
}

// A residual curve like the solver's: geometric decay over 40 iterations, three channels.
std::vector<PlotSeries> residual_series() {
    std::vector<PlotSeries> series;
    const char* names[] = {"red", "green", "blue"};
    for (int c = 0; c < 3; ++c) {
        PlotSeries s;
        s.label = names[c];
        for (int i = 1; i <= 40; ++i) {
            s.x.push_back(i);
            s.y.push_back(std::pow(0.7 + 0.05 * c, i));
        }
        series.push_back(s);
    }
    return series;
}

}  // namespace

TEST(Plots, LogPlotIsWrittenAndNotBlank) {
    REQUIRE_DISPLAY();
    PlotOptions options;
    options.title = "Solver residual";
    options.x_label = "iteration";
    options.y_label = "residual";
    options.log_y = true;
    const fs::path png = scratch("residual.png");
    fs::remove(png);
    radbake::tools::write_plot(residual_series(), options, png);
    const auto image = radbake::test::read_png_rgb(png);
    EXPECT_EQ(image.width, 800);
    EXPECT_EQ(image.height, 500);
    // Text, grid, three curves and antialiasing: far more than a handful of colours.
    EXPECT_GT(image.distinct_colours(), 50u);
    // Each curve is 2 px wide and crosses most of the plot: hundreds of pixels of its colour.
    EXPECT_GT(count_colour(image, {31, 119, 180}, 40), 300u);
    EXPECT_GT(count_colour(image, {255, 127, 14}, 40), 300u);
    EXPECT_GT(count_colour(image, {44, 160, 44}, 40), 300u);
    // Mostly white background.
    EXPECT_GT(count_colour(image, {255, 255, 255}, 0), image.width * image.height / 2u);
}

TEST(Plots, MarkersOnlyAndLogXDropNonPositivePoints) {
    REQUIRE_DISPLAY();
    PlotSeries line{"path tracer", {0.0, 1.0, 2.0, 4.0, 8.0}, {1.0, 0.5, 0.25, 0.12, 0.06}};
    PlotSeries point{"whitted", {3.0}, {0.02}, true};
    PlotOptions options;
    options.title = "relMSE against time";
    options.x_label = "seconds";
    options.y_label = "relMSE";
    options.log_x = options.log_y = true;
    options.width = 640;
    options.height = 400;
    const fs::path png = scratch("relmse.png");
    radbake::tools::write_plot({line, point}, options, png);
    const auto image = radbake::test::read_png_rgb(png);
    EXPECT_EQ(image.width, 640);
    EXPECT_EQ(image.height, 400);
    EXPECT_GT(count_colour(image, {31, 119, 180}, 40), 100u);
    // One circle marker of size 10: tens of pixels in the second palette colour.
    EXPECT_GT(count_colour(image, {255, 127, 14}, 40), 20u);
}

TEST(Plots, OptionsPaletteReplacesTheDefault) {
    REQUIRE_DISPLAY();
    const auto series = residual_series();
    PlotOptions options;
    options.log_y = true;
    options.palette = {{200, 0, 0}, {255, 127, 14}};  // the third series takes the first again
    const fs::path png = scratch("coloured.png");
    radbake::tools::write_plot(series, options, png);
    const auto image = radbake::test::read_png_rgb(png);
    EXPECT_GT(count_colour(image, {200, 0, 0}, 30), 600u);
    // The first palette colour is not used by any series now.
    EXPECT_LT(count_colour(image, {31, 119, 180}, 20), 20u);
    EXPECT_GT(count_colour(image, {255, 127, 14}, 40), 300u);
}

TEST(Plots, ResidualPlotAgainstIterationAndTimeInChannelColours) {
    REQUIRE_DISPLAY();
    std::vector<radbake::radiosity::ResidualSample> history;
    for (int i = 0; i < 12; ++i) {
        const double r = std::pow(0.5, i);
        history.push_back({i, 0.01 * (i + 1), {r, 0.5 * r, 0.25 * r}});
    }
    const fs::path png = scratch("convergence.png");
    const fs::path time_png = radbake::tools::residual_time_plot_path(png);
    EXPECT_EQ(time_png.filename(), "convergence-time.png");
    fs::remove(png);
    fs::remove(time_png);
    radbake::tools::write_residual_plot(history, "gauss-seidel", png);
    for (const fs::path& p : {png, time_png}) {
        const auto image = radbake::test::read_png_rgb(p);
        // red, green and blue curves; the default palette's orange is not used.
        EXPECT_GT(count_colour(image, {214, 39, 40}, 40), 300u) << p;
        EXPECT_GT(count_colour(image, {44, 160, 44}, 40), 300u) << p;
        EXPECT_GT(count_colour(image, {31, 119, 180}, 40), 300u) << p;
        EXPECT_LT(count_colour(image, {255, 127, 14}, 20), 20u) << p;
    }
}

TEST(Plots, MismatchedSeriesIsInputError) {
    PlotSeries bad{"bad", {1.0, 2.0}, {1.0}};
    const fs::path png = scratch("bad.png");
    fs::remove(png);
    EXPECT_THROW(radbake::tools::write_plot({bad}, {}, png), radbake::InputError);
    EXPECT_FALSE(fs::exists(png));
}

TEST(Plots, MissingFolderIsInputError) {
    REQUIRE_DISPLAY();
    const fs::path png = scratch("no-such-folder") / "plot.png";
    EXPECT_THROW(radbake::tools::write_plot(residual_series(), {}, png), radbake::InputError);
}

TEST(Plots, NoDisplayIsInputErrorWithHint) {
    const char* saved = std::getenv("DISPLAY");
    const std::string keep = saved ? saved : "";
    unsetenv("DISPLAY");
    try {
        radbake::tools::write_plot(residual_series(), {}, scratch("nodisplay.png"));
        ADD_FAILURE() << "expected InputError";
    } catch (const radbake::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("xvfb-run -a"), std::string::npos) << e.what();
    }
    if (saved) setenv("DISPLAY", keep.c_str(), 1);
}
