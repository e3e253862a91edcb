#pragma once
// Runs the real radbake binary (RADBAKE_BINARY) through the shell and keeps what it printed:
// the helper of the end-to-end tests of the command line.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "mesh/input_files.h"
#include "scratch.h"

namespace radbake_test {

struct CliOutcome {
    int exit_code = -1;  ///< -1 when killed by a signal
    std::string out;     ///< stdout
    std::string err;     ///< stderr
};

/// Runs `radbake ARGUMENTS` in the scratch folder, after the shell words in `prefix` (as in
/// "ulimit -f 8;" or "env -u DISPLAY"); arguments are shell words, quote them as needed.
inline CliOutcome run_radbake(const std::string& arguments, const std::string& prefix = "") {
    const std::filesystem::path dir = scratch_dir();
    const std::filesystem::path out = dir / ".cli-stdout", err = dir / ".cli-stderr";
    const std::string command = "cd '" + dir.string() + "' && " + prefix + " '" + RADBAKE_BINARY +
                                "' " + arguments + " > '" + out.string() + "' 2> '" + err.string() +
                                "'";
    const int status = std::system(command.c_str());
    CliOutcome r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_text(out);
    r.err = read_text(err);
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return r;
}

/// Number of lines of `text` (a last line without its newline counts).
inline int line_count(const std::string& text) {
    int n = 0;
    for (char c : text) n += c == '\n';
    return n + (!text.empty() && text.back() != '\n');
}

/// Writes floor.obj, lamp.obj and room.json into the scratch folder and returns room.json: a
/// floor under a lamp facing down, seen by a 16 x 12 camera, so that a render or bake takes
/// milliseconds.
inline std::filesystem::path write_lit_scene() {
    write_file("floor.obj", "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 4 3 2\n");
    write_file("lamp.obj", "v -0.3 1 -0.3\nv 0.3 1 -0.3\nv 0.3 1 0.3\nv -0.3 1 0.3\nf 1 2 3 4\n");
    return write_file("room.json", R"({
  "camera": {"position": [0, 0.5, 3], "look_at": [0, 0.4, 0], "fov_y": 45,
             "width": 16, "height": 12},
  "materials": {"floor": {"type": "diffuse", "reflectance": 0.5},
                "lamp": {"type": "diffuse", "reflectance": 0.5, "emission": 10}},
  "objects": [{"mesh": "floor.obj", "material": "floor"}, {"mesh": "lamp.obj", "material": "lamp"}]
})");
}

}  // namespace radbake_test
