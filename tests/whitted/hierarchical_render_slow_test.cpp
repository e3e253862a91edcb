// The hierarchical bake of the Cornell box rendered with --gi baked against the path-traced
// reference in data/reference: lowering --error does not make the picture worse, and the final
// gather at the vertices is what makes it good.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "whitted/compare.h"
#include "whitted/whitted_renderer.h"

namespace radbake::whitted {
namespace {

const std::filesystem::path k_data = RADBAKE_DATA_DIR;

double baked_relmse(const mesh::Scene& scene, const Image& reference, float error,
                    int gather_rays = radiosity::k_default_gather_rays) {
    radiosity::BakeOptions bake_options;
    bake_options.method = radiosity::BakeMethod::hierarchical;
    bake_options.hierarchical.error = error;
    bake_options.hierarchical.gather.rays = gather_rays;
    const radiosity::Bake bake = radiosity::run_bake(scene, bake_options);
    WhittedOptions options;
    options.width = reference.width;
    options.height = reference.height;
    return compare_images(render_whitted(scene, bake, options), reference).relmse;
}

TEST(HierarchicalRender, LowerErrorIsNeverWorseAndTheFinalGatherIsWhatHelps) {
    const mesh::Scene scene = mesh::load_scene(k_data / "cornell-box/scene.json");
    const Image reference = read_exr(k_data / "reference/cornell-box-128.exr");
    // The 8192-spp reference carries about 1.6e-5 of relMSE itself (docs/path-tracer.md:
    // relMSE x spp of 0.13 at 128 x 128); differences below that are noise.
    const double noise = 2e-5;
    double previous = 1e30;
    std::string trail;
    for (const float error : {0.8f, 0.4f, 0.2f, 0.1f}) {
        const double relmse = baked_relmse(scene, reference, error);
        trail += " " + std::to_string(error) + ": " + std::to_string(relmse);
        EXPECT_LE(relmse, previous + noise) << trail;
        previous = relmse;
        if (error == 0.2f) {
            // Measured 3.4e-4 at 128 x 128 (the same bake gives 9.9e-5 at 256 x 256, where fewer
            // pixels straddle the edges).
            EXPECT_LE(relmse, 4e-4) << "the default error";
            // Without the gather the vertices are the means of the leaves around them.
            const double averaged = baked_relmse(scene, reference, error, 0);
            EXPECT_GT(averaged, 3.0 * relmse) << "without the final gather";
            RecordProperty("relmse_without_gather", std::to_string(averaged));
        }
    }
    RecordProperty("relmse_by_error", trail);
}

}  // namespace
}  // namespace radbake::whitted
