// bake.bin on a hand-built one-patch bake: its checksum is the FNV-1a that docs/bake-format.md
// names, and every number read back must be finite.
#include "radiosity/bake_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mesh/input_files.h"
#include "radiosity/bake_fixtures.h"

namespace radbake::radiosity {
namespace {

using radbake_test::input_error;
using radbake_test::without_dir;

TEST(BakeFile, ChecksumIsFnv1a64OfEveryPrecedingByte) {
    const auto file = radbake_test::scratch_file("bake.bin");
    write_bake_file(one_patch_bake(), file);
    const std::string bytes = radbake_test::read_text(file);
    ASSERT_GT(bytes.size(), 16u);
    // The reference, from the constants FNV's authors publish (not from radbake's code).
    std::uint64_t h = 14695981039346656037ull;
    for (std::size_t i = 0; i < bytes.size() - 8; ++i) {
        h ^= static_cast<unsigned char>(bytes[i]);
        h *= 1099511628211ull;
    }
    std::uint64_t stored = 0;
    for (int i = 0; i < 8; ++i) {
        stored |= std::uint64_t(static_cast<unsigned char>(bytes[bytes.size() - 8 + i])) << (8 * i);
    }
    EXPECT_EQ(stored, h);
    EXPECT_EQ(static_cast<unsigned char>(bytes[8]), 2u);  // version 2: the corrected checksum
    const Bake back = read_bake_file(file);
    EXPECT_EQ(back.radiosity[0][2], 3.0f);
}

TEST(BakeFile, NonFiniteValuesWithAnIntactChecksumAreRefused) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    struct Change {
        const char* what;
        void (*apply)(Bake&, float);
        float value;
    };
    const std::vector<Change> changes = {
        {"radiosity", [](Bake& b, float x) { b.radiosity[0][1] = x; }, nan},
        {"indirect radiosity", [](Bake& b, float x) { b.indirect[1][0] = x; }, inf},
        {"reflectance", [](Bake& b, float x) { b.patches.patches[0].reflectance[2] = x; }, nan},
        {"emittance", [](Bake& b, float x) { b.patches.patches[0].emittance[0] = x; }, -inf},
        {"patch area", [](Bake& b, float x) { b.patches.patches[0].area = x; }, nan},
        {"patch normal", [](Bake& b, float x) { b.patches.patches[0].normal[1] = x; }, nan},
        {"vertex position", [](Bake& b, float x) { b.patches.positions[2][0] = x; }, inf},
        {"radiance", [](Bake& b, float x) { b.vertices.radiance_back[1][1] = x; }, nan},
        {"indirect radiance", [](Bake& b, float x) { b.vertices.indirect_front[0][0] = x; }, nan},
        {"shading vertex position", [](Bake& b, float x) { b.vertices.positions[0][2] = x; }, nan},
        {"patch size", [](Bake& b, float x) { b.patches.max_edge = x; }, inf},
    };
    const auto file = radbake_test::scratch_file("bake.bin");
    for (const Change& c : changes) {
        Bake bake = one_patch_bake();
        c.apply(bake, c.value);
        write_bake_file(bake, file);  // the writer seals whatever it is given
        const std::string message = without_dir(input_error([&] { read_bake_file(file); }));
        EXPECT_EQ(
            message.rfind("bake.bin: corrupt bake file (" + std::string(c.what) + " at byte ", 0),
            0u)
            << message;
        EXPECT_NE(message.find("is not finite)"), std::string::npos) << message;
    }
}

}  // namespace
}  // namespace radbake::radiosity
