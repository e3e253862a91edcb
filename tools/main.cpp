// radbake: bake radiosity for static scenes, render them, and compare with a path-traced reference.
// Exit codes: 0 success, 2 bad input or usage, 1 internal error.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "mesh/errors.h"
#include "tools/cli_support.h"
#include "tools/commands.h"

int main(int argc, char** argv) {
    using namespace radbake;
    CLI::App app{
        "radbake: radiosity and global-illumination precompute for static scenes.\n"
        "Bakes patch radiosity with Embree form factors, renders with a Whitted ray tracer on the\n"
        "bake or with a path tracer (the reference), compares and filters images and shows the "
        "bake.",
        "radbake"};
    app.require_subcommand(1);
    // One line, like every other error (CLI11's default adds "Run with --help ..." on a second).
    app.failure_message([](const CLI::App*, const CLI::Error& e) {
        return "radbake: error: " + std::string(e.what()) + " (see --help)\n";
    });
    app.set_version_flag("--version", "radbake 0.1.0");
    app.footer(
        "--quiet, --threads and --max-memory go before or after the command: `radbake render "
        "scene.json --quiet ...` is `radbake --quiet render scene.json ...`.\n"
        "Exit codes: 0 success, 2 bad input or usage (one line naming the file or option), 1 "
        "internal error.");
    tools::CommonOptions common;
    tools::add_common_options(app, common);
    tools::add_render_command(app, common);
    tools::add_bake_command(app, common);
    tools::add_compare_command(app, common);
    tools::add_view_command(app, common);
    tools::add_demo_command(app, common);
    tools::add_filter_command(app, common);
    tools::add_plot_command(app, common);
    // The global options again on every subcommand, so that they may follow its name
    // (`radbake render scene.json --quiet`); both copies set the same CommonOptions.
    for (CLI::App* command : app.get_subcommands([](CLI::App*) { return true; })) {
        tools::add_common_options(*command, common);
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    } catch (const InputError& e) {
        std::fprintf(stderr, "radbake: error: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "radbake: internal error: %s\n", e.what());
        return 1;
    }
    return 0;
}
