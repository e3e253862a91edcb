// libFuzzer harness: a scene file (scene.json, docs/scene-format.md) read by load_scene, beside
// one small model of each format so that mesh references reach the model readers. Bad input must
// end in radbake::InputError; anything else (a crash, a sanitizer report, another exception, a
// hang) is a finding.
#include <cstdint>

#include "fuzz_file.h"
#include "mesh/errors.h"
#include "mesh/scene_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const bool models = [] {
        radbake_fuzz::write_input("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        radbake_fuzz::write_input("tri.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
        radbake_fuzz::write_input("tri.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                  "property float y\nproperty float z\nelement face 1\n"
                                  "property list uchar int vertex_indices\nend_header\n"
                                  "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
        return true;
    }();
    (void)models;
    const auto path = radbake_fuzz::write_input("scene.json", radbake_fuzz::as_text(data, size));
    try {
        radbake::mesh::load_scene(path);
    } catch (const radbake::InputError&) {
    }
    return 0;
}
