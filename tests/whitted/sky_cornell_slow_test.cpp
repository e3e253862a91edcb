// The sky-lit Cornell box (data/cornell-sky: the lamp, and the sky through the open front)
// against its 4096-spp reference (data/reference/cornell-sky-128.exr, commands in
// data/reference/README.md): the path tracer converges like on the plain box, and the Whitted
// renderer on the default bake stays within relMSE 0.005.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "whitted/compare.h"
#include "whitted/path_tracer.h"
#include "whitted/whitted_renderer.h"

namespace radbake::whitted {
namespace {

const std::filesystem::path k_data = RADBAKE_DATA_DIR;

/// relMSE of a 256-spp path-traced render (seed 0) against a reference made with seed 7.
double relmse_at_256_spp(const std::filesystem::path& scene, const Image& ref) {
    RenderOptions options;
    options.samples_per_pixel = 256;
    options.width = ref.width;
    options.height = ref.height;
    return compare_images(path_trace(mesh::load_scene(scene), options), ref).relmse;
}

TEST(SkyCornell, PathTracerConvergesLikeThePlainBox) {
    const double box = relmse_at_256_spp(k_data / "cornell-box/scene.json",
                                         read_exr(k_data / "reference/cornell-box-128.exr"));
    const double sky = relmse_at_256_spp(k_data / "cornell-sky/scene.json",
                                         read_exr(k_data / "reference/cornell-sky-128.exr"));
    std::printf("relMSE at 256 spp: plain box %.3g, sky-lit box %.3g\n", box, sky);
    // Measured 5.2e-4 and 5.8e-4 (the sky-lit reference has 4096 spp, the plain one 8192).
    EXPECT_LT(sky, 1.25 * box);
}

TEST(SkyCornell, WhittedOnTheBakeMatchesTheReference) {
    const mesh::Scene scene = mesh::load_scene(k_data / "cornell-sky/scene.json");
    const radiosity::Bake bake = radiosity::run_bake(scene, radiosity::BakeOptions{});
    EXPECT_GT(bake.stats.energy.sky_received[1], bake.stats.energy.emitted[1])
        << "the sky should matter in this scene";
    const Image ref = read_exr(k_data / "reference/cornell-sky-128.exr");
    WhittedOptions options;
    options.samples_per_pixel = 16;
    options.width = ref.width;
    options.height = ref.height;
    const double relmse = compare_images(render_whitted(scene, bake, options), ref).relmse;
    std::printf("Whitted on the bake: relMSE %.3g\n", relmse);
    EXPECT_LT(relmse, 0.005);
}

}  // namespace
}  // namespace radbake::whitted
