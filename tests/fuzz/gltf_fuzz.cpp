// libFuzzer harness: a glTF model loaded as a single-model scene: a .glb when the input starts
// with the binary magic "glTF", else a .gltf. Bad input must end in radbake::InputError.
#include <cstdint>

#include "fuzz_file.h"
#include "mesh/errors.h"
#include "mesh/scene_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes = radbake_fuzz::as_text(data, size);
    const bool binary = bytes.substr(0, 4) == "glTF";
    const auto path = radbake_fuzz::write_input(binary ? "m.glb" : "m.gltf", bytes);
    try {
        radbake::mesh::load_scene(path);
    } catch (const radbake::InputError&) {
    }
    return 0;
}
