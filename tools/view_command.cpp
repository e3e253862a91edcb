#include "tools/commands.h"

namespace radbake::tools {

// Scaffolding until the view subcommand lands: registered so that --help lists it.
void add_view_command(CLI::App& app, const CommonOptions&) {
    auto* cmd = app.add_subcommand("view", "(not built yet)");
    cmd->callback([] { throw std::runtime_error("radbake view is not built yet"); });
}

}  // namespace radbake::tools
