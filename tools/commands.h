#pragma once
// Each radbake subcommand registers itself on the top-level app: it declares its options,
// parses them into its own options struct and calls the libraries.
#include <CLI/CLI.hpp>

namespace radbake::tools {

/// Options every subcommand shares, set on the top-level app.
struct CommonOptions {
    bool quiet = false;  ///< no progress bars, no summaries; errors still go to stderr
    int threads = 0;     ///< 0: all cores
};

void add_render_command(CLI::App& app, const CommonOptions& common);
void add_bake_command(CLI::App& app, const CommonOptions& common);
void add_compare_command(CLI::App& app, const CommonOptions& common);
void add_view_command(CLI::App& app, const CommonOptions& common);
void add_demo_command(CLI::App& app, const CommonOptions& common);
void add_filter_command(CLI::App& app, const CommonOptions& common);

}  // namespace radbake::tools
