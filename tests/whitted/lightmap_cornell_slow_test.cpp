// --gi lightmap on the default bake of the Cornell box, against the path-traced reference in
// data/reference: the lightmap at its default texel size must not be measurably worse than the
// bake it samples (--gi baked), and must get worse when its texels grow far past the patches.
#include <gtest/gtest.h>

#include <filesystem>

#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "radiosity/lightmap.h"
#include "whitted/compare.h"
#include "whitted/whitted_renderer.h"

namespace radbake::whitted {
namespace {

const std::filesystem::path k_data = RADBAKE_DATA_DIR;

TEST(LightmapCornell, DefaultTexelSizeMatchesTheBakeAndCoarseTexelsDoNot) {
    const mesh::Scene scene = mesh::load_scene(k_data / "cornell-box/scene.json");
    const Image reference = read_exr(k_data / "reference/cornell-box-128.exr");
    const radiosity::Bake bake = radiosity::run_bake(scene, radiosity::BakeOptions{});
    WhittedOptions options;
    options.width = reference.width;
    options.height = reference.height;
    const double baked = compare_images(render_whitted(scene, bake, options), reference).relmse;

    options.gi = GiMode::lightmap;
    const radiosity::Lightmap fine = radiosity::make_lightmap(bake, {});
    options.lightmap = &fine;
    const ImageMetrics m = compare_images(render_whitted(scene, bake, options), reference);
    EXPECT_LE(m.relmse, 0.004);
    EXPECT_LE(m.relmse, 1.05 * baked) << "baked " << baked;
    for (int c = 0; c < 3; ++c) EXPECT_LE(std::fabs(m.mean_relative_difference[c]), 0.02) << c;

    radiosity::LightmapOptions coarse_options;
    coarse_options.atlas.texel_size = 64;  // 9 texels across a wall, patch edges are 35
    coarse_options.atlas.page_size = 128;
    const radiosity::Lightmap coarse = radiosity::make_lightmap(bake, coarse_options);
    options.lightmap = &coarse;
    const double worse = compare_images(render_whitted(scene, bake, options), reference).relmse;
    EXPECT_GT(worse, 1.2 * m.relmse);
}

}  // namespace
}  // namespace radbake::whitted
