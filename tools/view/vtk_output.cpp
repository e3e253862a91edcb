#include "tools/view/vtk_output.h"

#include <vtkOutputWindow.h>

namespace radbake::tools {

// NEVER drops what nobody observes but keeps error events flowing to observers (switching
// vtkObject's global warning display off would stop those too).
void silence_vtk_output() { vtkOutputWindow::GetInstance()->SetDisplayMode(vtkOutputWindow::NEVER); }

}  // namespace radbake::tools
