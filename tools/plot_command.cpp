// `radbake plot`: curves from a JSON file to a PNG, through the same VTK charts as the bake's
// convergence plots, so that benchmark scripts (scripts/bench-hierarchical.py) need nothing
// beyond radbake to draw their figures.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/json_reader.h"
#include "tools/cli_support.h"
#include "tools/commands.h"
#include "tools/view/plots.h"

namespace radbake::tools {
namespace {

struct PlotCommandOptions {
    std::string input, output;
    bool log_x = false, log_y = false;
};

/// The plot file: {"title", "x_label", "y_label" (strings, optional), "series": [{"label",
/// "x": [numbers], "y": [numbers], "markers_only" (optional bool)}]}.
std::pair<std::vector<PlotSeries>, PlotOptions> read_plot_file(const std::string& path) {
    const mesh::Json j = mesh::read_json_file(path);
    const mesh::JsonChecker check(path);
    check.expect_object(j, "(top level)");
    check.check_keys(j, "(top level)", {"title", "x_label", "y_label", "series"});
    PlotOptions options;
    if (j.contains("title")) options.title = check.string(j["title"], "title");
    if (j.contains("x_label")) options.x_label = check.string(j["x_label"], "x_label");
    if (j.contains("y_label")) options.y_label = check.string(j["y_label"], "y_label");
    if (!j.contains("series") || !j["series"].is_array() || j["series"].empty()) {
        check.fail("series", "want a non-empty array of curves");
    }
    std::vector<PlotSeries> series;
    for (std::size_t i = 0; i < j["series"].size(); ++i) {
        const std::string key = mesh::JsonChecker::index("series", i);
        const mesh::Json& s = j["series"][i];
        check.expect_object(s, key);
        check.check_keys(s, key, {"label", "x", "y", "markers_only"});
        PlotSeries out;
        if (s.contains("label")) out.label = check.string(s["label"], key + ".label");
        for (const char* axis : {"x", "y"}) {
            const std::string akey = mesh::JsonChecker::child(key, axis);
            if (!s.contains(axis) || !s[axis].is_array()) check.fail(akey, "want an array");
            std::vector<double>& values = axis[0] == 'x' ? out.x : out.y;
            for (std::size_t k = 0; k < s[axis].size(); ++k) {
                values.push_back(check.number(s[axis][k], mesh::JsonChecker::index(akey, k)));
            }
        }
        if (out.x.size() != out.y.size()) {
            check.fail(key, std::to_string(out.x.size()) + " x values and " +
                                std::to_string(out.y.size()) + " y values");
        }
        if (s.contains("markers_only")) {
            if (!s["markers_only"].is_boolean()) check.fail(key + ".markers_only", "want a bool");
            out.markers_only = s["markers_only"].get<bool>();
        }
        series.push_back(std::move(out));
    }
    return {std::move(series), options};
}

void run_plot(const PlotCommandOptions& o, const CommonOptions& common) {
    auto [series, options] = read_plot_file(o.input);
    options.log_x = o.log_x;
    options.log_y = o.log_y;
    check_output_file(o.output, "output", "");
    write_plot(series, options, o.output);  // opens the display, or says how to get one
    if (!common.quiet) {
        std::printf("%zu curves from %s -> %s\n", series.size(), o.input.c_str(), o.output.c_str());
    }
}

}  // namespace

void add_plot_command(CLI::App& app, const CommonOptions& common) {
    auto options = std::make_shared<PlotCommandOptions>();
    auto* cmd = app.add_subcommand(
        "plot",
        "Draw curves from a JSON file to a PNG (VTK charts; needs a display, e.g. xvfb-run).\n"
        "The file: {\"title\": ..., \"x_label\": ..., \"y_label\": ..., \"series\": [{\"label\": "
        "...,\n\"x\": [...], \"y\": [...], \"markers_only\": false}]}. "
        "scripts/bench-hierarchical.py writes one.");
    cmd->add_option("input", options->input, "Plot file (.json)")->required();
    cmd->add_option("output", options->output, "Output picture (.png)")->required();
    cmd->add_flag("--log-x", options->log_x, "Logarithmic x axis (points <= 0 are left out)");
    cmd->add_flag("--log-y", options->log_y, "Logarithmic y axis (points <= 0 are left out)");
    cmd->callback([options, &common] { run_plot(*options, common); });
}

}  // namespace radbake::tools
