#include "tools/commands.h"

namespace radbake::tools {

// Scaffolding until the demo subcommand lands: registered so that --help lists it.
void add_demo_command(CLI::App& app, const CommonOptions&) {
    auto* cmd = app.add_subcommand("demo", "(not built yet)");
    cmd->callback([] { throw std::runtime_error("radbake demo is not built yet"); });
}

}  // namespace radbake::tools
