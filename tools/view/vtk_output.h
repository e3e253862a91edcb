#pragma once
// VTK reports warnings and errors to a global output window (stderr, or a dialog). radbake turns
// the ones that matter into exceptions itself, so VTK's own messages are switched off.

namespace radbake::tools {

/// Silences VTK's global output window for the rest of the process. Idempotent.
void silence_vtk_output();

}  // namespace radbake::tools
