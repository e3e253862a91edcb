// libFuzzer harness: an OpenEXR image read as `compare` and `filter` read theirs (read_exr, then
// check_finite). Bad input must end in radbake::InputError.
#include <cstdint>

#include "fuzz_file.h"
#include "mesh/errors.h"
#include "mesh/image.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = radbake_fuzz::write_input("a.exr", radbake_fuzz::as_text(data, size));
    try {
        const radbake::Image image = radbake::read_exr(path);
        radbake::check_finite(image, path);
    } catch (const radbake::InputError&) {
    }
    return 0;
}
