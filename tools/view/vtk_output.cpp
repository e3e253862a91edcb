#include "tools/view/vtk_output.h"

#include <vtkLogger.h>
#include <vtkOutputWindow.h>

namespace radbake::tools {

// NEVER drops what nobody observes but keeps error events flowing to observers (switching
// vtkObject's global warning display off would stop those too). VTK 9 also copies every message
// to its logger on stderr, which is switched off as well.
void silence_vtk_output() {
    vtkOutputWindow::GetInstance()->SetDisplayMode(vtkOutputWindow::NEVER);
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
}

}  // namespace radbake::tools
