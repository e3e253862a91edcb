// libFuzzer harness: a PNG read by read_png (stb_image), as `compare` reads its PNG inputs. Bad
// input must end in radbake::InputError.
#include <cstdint>

#include "fuzz_file.h"
#include "mesh/errors.h"
#include "mesh/image.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = radbake_fuzz::write_input("a.png", radbake_fuzz::as_text(data, size));
    try {
        radbake::read_png(path);
    } catch (const radbake::InputError&) {
    }
    return 0;
}
