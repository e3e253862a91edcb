#include "tools/view/display.h"

#include <dlfcn.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include "mesh/errors.h"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#define RADBAKE_LEAK_CHECKED 1
#else
#define RADBAKE_LEAK_CHECKED 0
#endif

namespace radbake::tools {

namespace {

// Under LeakSanitizer (scripts/test.sh --sanitize) the allocations this thread makes while an
// X connection is open are not leak-checked. The OpenGL driver VTK loads through GLX (Mesa's,
// under Xvfb) keeps 240 bytes until exit, allocated from a library it has unloaded by then: the
// report names no module ("<unknown module>"), so scripts/lsan.supp cannot suppress it by name.
void pause_leak_checks() {
#if RADBAKE_LEAK_CHECKED
    __lsan_disable();
#endif
}
void resume_leak_checks() {
#if RADBAKE_LEAK_CHECKED
    __lsan_enable();
#endif
}

// libX11 is reached through dlopen so that this file needs neither its headers nor a link line
// of its own; VTK's OpenGL module loads the same library anyway.
using OpenDisplayFn = void* (*)(const char*);
using CloseDisplayFn = int (*)(void*);

const char* display_name() {
    const char* name = std::getenv("DISPLAY");
    return (name == nullptr || *name == '\0') ? nullptr : name;
}

// XOpenDisplay on a busy machine sometimes fails at connect() with EAGAIN or ECONNRESET (seen
// on Xvfb here in about 3% of attempts); a real absence of a server fails every time. So try a
// few times, 50 ms apart, before calling the display missing.
void* open_with_retries(void* library, const char* name) {
    auto open_display = reinterpret_cast<OpenDisplayFn>(dlsym(library, "XOpenDisplay"));
    if (open_display == nullptr) return nullptr;
    constexpr int k_attempts = 20;
    for (int attempt = 0; attempt < k_attempts; ++attempt) {
        if (void* display = open_display(name)) return display;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return nullptr;
}

void close_display(void* library, void* display) {
    if (auto close = reinterpret_cast<CloseDisplayFn>(dlsym(library, "XCloseDisplay"))) {
        close(display);
    }
}

}  // namespace

XDisplay::XDisplay(std::string_view command) {
    pause_leak_checks();
    const char* name = display_name();
    if (name != nullptr) {
        m_library = dlopen("libX11.so.6", RTLD_LAZY | RTLD_LOCAL);
        if (m_library != nullptr) m_display = open_with_retries(m_library, name);
    }
    if (m_display != nullptr) return;
    if (m_library != nullptr) dlclose(m_library);
    resume_leak_checks();
    const std::string why = name == nullptr ? "DISPLAY is not set"
                                            : "cannot open X display \"" + std::string(name) + "\"";
    const std::string example =
        command.empty() ? "radbake ..." : "radbake " + std::string(command) + " ...";
    throw InputError("no X display (" + why +
                     "): VTK renders through X11 even offscreen; run headless with `xvfb-run -a " +
                     example + "`");
}

XDisplay::~XDisplay() {
    if (m_display != nullptr) close_display(m_library, m_display);
    if (m_library != nullptr) dlclose(m_library);
    if (m_display != nullptr) resume_leak_checks();
}

XDisplay::XDisplay(XDisplay&& other) noexcept
    : m_display(other.m_display), m_library(other.m_library) {
    // The pause moves with the connection: only the object that holds it resumes checks.
    other.m_display = nullptr;
    other.m_library = nullptr;
}

bool display_available() {
    if (display_name() == nullptr) return false;
    try {
        XDisplay probe("");
        return true;
    } catch (const InputError&) {
        return false;
    }
}

}  // namespace radbake::tools
