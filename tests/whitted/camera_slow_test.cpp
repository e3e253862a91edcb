// The camera variants of the Cornell box (data/scenes/cornell-thin-lens.json and
// cornell-orthographic.json) path-traced at 256 spp against their 4096-spp references in
// data/reference (data/reference/README.md has the commands): their error is that of an
// unbiased render, of the order of the plain box's against its own reference at the same spp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "whitted/compare.h"
#include "whitted/path_tracer.h"

namespace radbake::whitted {
namespace {

const std::filesystem::path k_data = RADBAKE_DATA_DIR;

struct Errors {
    double relmse = 0;          ///< over the whole image
    double away_from_lamp = 0;  ///< over pixels whose reference is below 1 in every channel
};

// relMSE (compare.h's definition) at 256 spp, seed 0, against a reference made with seed 7.
Errors errors_at_256_spp(const std::string& scene, const std::string& reference) {
    const Image ref = read_exr(k_data / "reference" / reference);
    RenderOptions options;
    options.samples_per_pixel = 256;
    options.width = ref.width;
    options.height = ref.height;
    const Image test = path_trace(mesh::load_scene(k_data / scene), options);
    Errors e;
    e.relmse = compare_images(test, ref).relmse;
    // The lamp: reference pixels at 1 or more in some channel, grown by 4 pixels (its blur).
    const int w = ref.width, h = ref.height;
    std::vector<bool> near_lamp(ref.pixels.size(), false);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            if (ref.at(x, y).maxCoeff() < 1.0f) continue;
            for (int j = std::max(0, y - 4); j <= std::min(h - 1, y + 4); ++j) {
                for (int i = std::max(0, x - 4); i <= std::min(w - 1, x + 4); ++i) {
                    near_lamp[static_cast<std::size_t>(j * w + i)] = true;
                }
            }
        }
    }
    double sum = 0;
    int count = 0;
    for (std::size_t p = 0; p < ref.pixels.size(); ++p) {
        if (near_lamp[p]) continue;
        for (int c = 0; c < 3; ++c) {
            const double d = double(test.pixels[p][c]) - ref.pixels[p][c];
            sum += d * d / (double(ref.pixels[p][c]) * ref.pixels[p][c] + k_relative_error_epsilon);
        }
        count += 3;
    }
    e.away_from_lamp = sum / count;
    std::printf("%s: relMSE %.3g, away from the lamp %.3g\n", scene.c_str(), e.relmse,
                e.away_from_lamp);
    return e;
}

TEST(CameraReference, ThinLensAndOrthographicBoxesConvergeLikeThePlainBox) {
    const Errors box = errors_at_256_spp("cornell-box/scene.json", "cornell-box-128.exr");
    const Errors lens =
        errors_at_256_spp("scenes/cornell-thin-lens.json", "cornell-thin-lens-128.exr");
    const Errors ortho =
        errors_at_256_spp("scenes/cornell-orthographic.json", "cornell-orthographic-128.exr");
    // Measured at this commit: box 5.15e-4 (5.10e-4 away from the lamp), thin lens 7.53e-4
    // (5.80e-4), orthographic 3.64e-4. The thin lens's extra error is its blurred lamp: pixels
    // that see the lamp (L_e 18) through part of the lens; elsewhere it is within 15% of the box.
    // With film and lens drawn as two independent Sobol' pairs it was 9.73e-4.
    EXPECT_LT(box.relmse, 1e-3);
    EXPECT_LT(ortho.relmse, 1.5 * box.relmse);
    EXPECT_LT(lens.away_from_lamp, 1.5 * box.away_from_lamp);
    EXPECT_LT(lens.relmse, 2.0 * box.relmse);
}

}  // namespace
}  // namespace radbake::whitted
