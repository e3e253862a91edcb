#pragma once
// Debian's VTK renders through X11 only, offscreen too: every VTK picture needs an X server.
// The connection is opened here, before VTK touches X, so a missing display is a clear error
// rather than VTK's abort(), and is handed to VTK (vtkRenderWindow::SetDisplayId).
#include <string_view>

namespace radbake::tools {

/// An open connection to the X display named by DISPLAY (an Xlib `Display*`), closed on
/// destruction. Outlive every VTK window that uses it.
class XDisplay {
public:
    /// Throws radbake::InputError with a one-line hint to run under a virtual X server
    /// (`xvfb-run -a radbake <command> ...`, or `radbake ...` for an empty command) when DISPLAY
    /// is unset or cannot be opened.
    explicit XDisplay(std::string_view command);
    ~XDisplay();
    XDisplay(XDisplay&& other) noexcept;
    XDisplay& operator=(XDisplay&&) = delete;
    XDisplay(const XDisplay&) = delete;
    XDisplay& operator=(const XDisplay&) = delete;

    /// The Xlib Display*, for vtkRenderWindow::SetDisplayId.
    void* handle() const { return m_display; }

private:
    void* m_display = nullptr;
    void* m_library = nullptr;  // libX11, held open while the connection is
};

/// True when DISPLAY is set and an X connection to it opens.
bool display_available();

}  // namespace radbake::tools
