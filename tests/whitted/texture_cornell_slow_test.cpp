// The textured Cornell box (data/cornell-textured, docs/textures.md) against its 4096-spp
// path-traced reference in data/reference (data/reference/README.md has the command): the path
// tracer converges on it as on the plain box (relMSE x spp alike), and the Whitted renderer on a
// bake, which shows texture detail through rho(texel) / rho(patch), stays within relMSE 0.005.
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

double path_traced_relmse(const std::string& scene, const Image& reference, int spp) {
    RenderOptions options;
    options.samples_per_pixel = spp;
    options.width = reference.width;
    options.height = reference.height;
    return compare_images(path_trace(mesh::load_scene(k_data / scene), options), reference).relmse;
}

TEST(TexturedCornell, PathTracerConvergesAsOnThePlainBox) {
    const Image plain = read_exr(k_data / "reference/cornell-box-128.exr");
    const Image textured = read_exr(k_data / "reference/cornell-textured-128.exr");
    const double box = path_traced_relmse("cornell-box/scene.json", plain, 256);
    const double tex = path_traced_relmse("cornell-textured/scene.json", textured, 256);
    std::printf("relMSE at 256 spp: plain %.3g, textured %.3g\n", box, tex);
    EXPECT_LT(box, 1e-3);
    EXPECT_LT(tex, 1.5 * box);
}

TEST(TexturedCornell, WhittedOnTheBakeMatchesThePathTracer) {
    const mesh::Scene scene = mesh::load_scene(k_data / "cornell-textured/scene.json");
    const Image reference = read_exr(k_data / "reference/cornell-textured-128.exr");
    const radiosity::Bake bake = radiosity::run_bake(scene, radiosity::BakeOptions{});
    WhittedOptions options;
    options.width = reference.width;
    options.height = reference.height;
    const ImageMetrics m = compare_images(render_whitted(scene, bake, options), reference);
    std::printf("Whitted --gi baked on the textured box: relMSE %.3g\n", m.relmse);
    EXPECT_LE(m.relmse, 0.005);
}

}  // namespace
}  // namespace radbake::whitted
