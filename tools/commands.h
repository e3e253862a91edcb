#pragma once
// Each radbake subcommand registers itself on the top-level app: it declares its options,
// parses them into its own options struct and calls the libraries.
#include <CLI/CLI.hpp>
#include <optional>

namespace radbake::tools {

/// Options every subcommand shares, accepted before or after the subcommand's name.
struct CommonOptions {
    bool quiet = false;  ///< no progress bars, no summaries; warnings and errors still print
    int threads = 0;     ///< 0: all cores
    std::optional<double> max_memory_gb;  ///< bound of a bake's or render's plan; default 80% RAM
};

void add_render_command(CLI::App& app, const CommonOptions& common);
void add_bake_command(CLI::App& app, const CommonOptions& common);
void add_compare_command(CLI::App& app, const CommonOptions& common);
void add_view_command(CLI::App& app, const CommonOptions& common);
void add_demo_command(CLI::App& app, const CommonOptions& common);
void add_filter_command(CLI::App& app, const CommonOptions& common);
void add_plot_command(CLI::App& app, const CommonOptions& common);

}  // namespace radbake::tools
