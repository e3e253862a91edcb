// The Whitted renderer on a real bake of the diffuse Cornell box, against a high-spp path-traced
// reference kept in data/reference (see data/reference/README.md for the command that made it):
// the image error and means, and the error falling as patches get smaller.
#include <gtest/gtest.h>

#include <filesystem>

#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "whitted/compare.h"
#include "whitted/whitted_renderer.h"

namespace radbake::whitted {
namespace {

const std::filesystem::path k_data = RADBAKE_DATA_DIR;

class CornellBox : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        s_scene = new mesh::Scene(mesh::load_scene(k_data / "cornell-box/scene.json"));
        s_reference = new Image(read_exr(k_data / "reference/cornell-box-128.exr"));
        s_bake = new radiosity::Bake(radiosity::run_bake(*s_scene, radiosity::BakeOptions{}));
    }
    static void TearDownTestSuite() {
        delete s_scene;
        delete s_reference;
        delete s_bake;
    }
    static ImageMetrics render_and_compare(const radiosity::Bake& bake,
                                           const WhittedOptions& base) {
        WhittedOptions options = base;
        options.width = s_reference->width;
        options.height = s_reference->height;
        return compare_images(render_whitted(*s_scene, bake, options), *s_reference);
    }
    static mesh::Scene* s_scene;
    static Image* s_reference;
    static radiosity::Bake* s_bake;
};
mesh::Scene* CornellBox::s_scene = nullptr;
Image* CornellBox::s_reference = nullptr;
radiosity::Bake* CornellBox::s_bake = nullptr;

TEST_F(CornellBox, WhittedOnTheDefaultBakeMatchesThePathTracer) {
    ASSERT_EQ(s_reference->width, 128);
    for (GiMode gi : {GiMode::baked, GiMode::direct_baked}) {
        WhittedOptions options;
        options.gi = gi;
        const ImageMetrics m = render_and_compare(*s_bake, options);
        EXPECT_LE(m.relmse, 0.01) << static_cast<int>(gi);
        for (int c = 0; c < 3; ++c) {
            EXPECT_LE(std::fabs(m.mean_relative_difference[c]), 0.02)
                << "gi " << static_cast<int>(gi) << " channel " << c;
        }
        EXPECT_GT(m.ssim, 0.9);
    }
}

TEST_F(CornellBox, FinalGatherMatchesThePathTracer) {
    WhittedOptions options;
    options.gi = GiMode::gather;
    options.samples_per_pixel = 4;
    const ImageMetrics m = render_and_compare(*s_bake, options);
    EXPECT_LE(m.relmse, 0.02);
    for (int c = 0; c < 3; ++c) EXPECT_LE(std::fabs(m.mean_relative_difference[c]), 0.03) << c;
}

TEST_F(CornellBox, ErrorFallsAsPatchesGetSmaller) {
    double previous[2] = {1e30, 1e30};
    for (std::size_t count : {500u, 2000u, 0u}) {  // 0: the default bake (about 10,000)
        radiosity::Bake coarse;
        const radiosity::Bake* bake = s_bake;
        if (count != 0) {
            radiosity::BakeOptions options;
            options.patches.target_count = count;
            coarse = radiosity::run_bake(*s_scene, options);
            bake = &coarse;
        }
        for (int flat = 0; flat < 2; ++flat) {
            WhittedOptions options;
            options.shading = flat ? BakeShading::flat : BakeShading::smooth;
            const double relmse = render_and_compare(*bake, options).relmse;
            EXPECT_LT(relmse * 1.3, previous[flat])
                << bake->patches.patches.size() << " patches, flat " << flat;
            previous[flat] = relmse;
        }
    }
}

}  // namespace
}  // namespace radbake::whitted
