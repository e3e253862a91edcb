#include "tools/commands.h"

namespace radbake::tools {

// Scaffolding until the compare subcommand lands: registered so that --help lists it.
void add_compare_command(CLI::App& app, const CommonOptions&) {
    auto* cmd = app.add_subcommand("compare", "(not built yet)");
    cmd->callback([] { throw std::runtime_error("radbake compare is not built yet"); });
}

}  // namespace radbake::tools
