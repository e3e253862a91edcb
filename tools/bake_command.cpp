#include "tools/commands.h"

namespace radbake::tools {

// Scaffolding until the bake subcommand lands: registered so that --help lists it.
void add_bake_command(CLI::App& app, const CommonOptions&) {
    auto* cmd = app.add_subcommand("bake", "(not built yet)");
    cmd->callback([] { throw std::runtime_error("radbake bake is not built yet"); });
}

}  // namespace radbake::tools
