#include "tools/view/display.h"

#include <dlfcn.h>

#include <cstdlib>
#include <string>

#include "mesh/errors.h"

namespace radbake::tools {

namespace {

// libX11 is reached through dlopen so that this file needs neither its headers nor a link line
// of its own; VTK's OpenGL module loads the same library anyway.
using OpenDisplayFn = void* (*)(const char*);
using CloseDisplayFn = int (*)(void*);

bool x_display_opens(const char* name) {
    void* x11 = dlopen("libX11.so.6", RTLD_LAZY | RTLD_LOCAL);
    if (x11 == nullptr) return false;
    auto open_display = reinterpret_cast<OpenDisplayFn>(dlsym(x11, "XOpenDisplay"));
    auto close_display = reinterpret_cast<CloseDisplayFn>(dlsym(x11, "XCloseDisplay"));
    bool opened = false;
    if (open_display != nullptr && close_display != nullptr) {
        if (void* display = open_display(name)) {
            opened = true;
            close_display(display);
        }
    }
    dlclose(x11);
    return opened;
}

}  // namespace

bool display_available() {
    const char* name = std::getenv("DISPLAY");
    if (name == nullptr || *name == '\0') return false;
    return x_display_opens(name);
}

void require_display(std::string_view command) {
    if (display_available()) return;
    const char* name = std::getenv("DISPLAY");
    const std::string why = (name == nullptr || *name == '\0')
                                ? "DISPLAY is not set"
                                : "cannot open X display \"" + std::string(name) + "\"";
    throw InputError("radbake " + std::string(command) + ": no X display (" + why +
                     "); VTK renders through X11 even offscreen, so run headless with `xvfb-run "
                     "-a radbake " +
                     std::string(command) + " ...`");
}

}  // namespace radbake::tools
