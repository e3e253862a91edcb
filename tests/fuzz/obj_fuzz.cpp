// libFuzzer harness: an OBJ model and its MTL library, loaded as a single-model scene. The input
// is the OBJ, then optionally a line "#@mtl" and the MTL file m.mtl (which the OBJ's `mtllib m.mtl`
// names). Bad input must end in radbake::InputError.
#include <cstdint>

#include "fuzz_file.h"
#include "mesh/errors.h"
#include "mesh/scene_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto [obj, mtl] = radbake_fuzz::split(radbake_fuzz::as_text(data, size), "\n#@mtl\n");
    radbake_fuzz::write_input("m.mtl", mtl);
    const auto path = radbake_fuzz::write_input("m.obj", obj);
    try {
        radbake::mesh::load_scene(path);
    } catch (const radbake::InputError&) {
    }
    return 0;
}
