// libFuzzer harness: an OFF model loaded as a single-model scene. Bad input must end in
// radbake::InputError.
#include <cstdint>

#include "fuzz_file.h"
#include "mesh/errors.h"
#include "mesh/scene_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = radbake_fuzz::write_input("m.off", radbake_fuzz::as_text(data, size));
    try {
        radbake::mesh::load_scene(path);
    } catch (const radbake::InputError&) {
    }
    return 0;
}
