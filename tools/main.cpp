// radbake: bake radiosity for static scenes, render them, and compare with a path-traced reference.
// Exit codes: 0 success, 2 bad input or usage, 1 internal error.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "mesh/errors.h"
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
    app.set_version_flag("--version", "radbake 0.1.0");
    tools::CommonOptions common;
    app.add_flag("-q,--quiet", common.quiet, "No progress bars or summaries (errors still print)");
    app.add_option("--threads", common.threads, "Worker threads (0: all cores)")
        ->check(CLI::NonNegativeNumber);
    tools::add_render_command(app, common);
    tools::add_bake_command(app, common);
    tools::add_compare_command(app, common);
    tools::add_view_command(app, common);
    tools::add_demo_command(app, common);
    tools::add_filter_command(app, common);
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
