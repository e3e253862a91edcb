#pragma once
// Debian's VTK renders through X11 only, offscreen too: every VTK picture needs an X server.
// These checks run before VTK touches X, so a missing display is a clear error, not a crash.
#include <string_view>

namespace radbake::tools {

/// True when DISPLAY is set and an X connection to it opens.
bool display_available();

/// Throws radbake::InputError with a one-line hint to run under a virtual X server
/// (`xvfb-run -a radbake <command> ...`) when display_available() is false.
void require_display(std::string_view command);

}  // namespace radbake::tools
