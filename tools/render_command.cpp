#include "tools/commands.h"

namespace radbake::tools {

// Scaffolding until the render subcommand lands: registered so that --help lists it.
void add_render_command(CLI::App& app, const CommonOptions&) {
    auto* cmd = app.add_subcommand("render", "(not built yet)");
    cmd->callback([] { throw std::runtime_error("radbake render is not built yet"); });
}

}  // namespace radbake::tools
