// libFuzzer harness: bake.bin read by read_bake_file (docs/bake-format.md). The harness rewrites
// the last 8 bytes with the FNV-1a checksum of the rest, so that mutations reach the parser
// instead of stopping at the checksum; a checksum mismatch is one line of code, tested elsewhere.
// Bad input must end in radbake::InputError.
#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "mesh/errors.h"
#include "mesh/fnv1a.h"
#include "radiosity/bake_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string bytes(radbake_fuzz::as_text(data, size));
    if (bytes.size() >= 8) {
        const std::uint64_t h = radbake::fnv1a64(bytes.data(), bytes.size() - 8);
        for (int i = 0; i < 8; ++i) bytes[bytes.size() - 8 + i] = static_cast<char>(h >> (8 * i));
    }
    const auto path = radbake_fuzz::write_input("bake.bin", bytes);
    try {
        radbake::radiosity::read_bake_file(path);
    } catch (const radbake::InputError&) {
    }
    return 0;
}
