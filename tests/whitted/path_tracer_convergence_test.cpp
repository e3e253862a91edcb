// Convergence of the path tracer against a long render of the same small scene: the error of an
// unbiased Monte Carlo estimator falls like 1 / spp, so relMSE * spp stays about constant.
#include <gtest/gtest.h>

#include "tests/whitted/scene_fixtures.h"
#include "whitted/path_tracer.h"

namespace radbake::whitted {
namespace {

// relMSE as the project defines it: mean over pixels and channels of (x - y)^2 / (y^2 + 0.01).
double rel_mse(const Image& x, const Image& y) {
    double sum = 0.0;
    for (std::size_t p = 0; p < x.pixels.size(); ++p) {
        for (int c = 0; c < 3; ++c) {
            const double d = static_cast<double>(x.pixels[p][c]) - y.pixels[p][c];
            const double r = y.pixels[p][c];
            sum += d * d / (r * r + 0.01);
        }
    }
    return sum / (3.0 * static_cast<double>(x.pixels.size()));
}

class Convergence : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        // The Cornell box seen slightly from above so that the lamp is out of view: pixels on
        // its edge have a heavy-tailed error at low spp that would make the statistic erratic.
        s_scene = new mesh::Scene(test::cornell_box(24, 24));
        s_scene->camera.look_at = Point3(278, 180, 0);
        s_geometry = new SceneGeometry(*s_scene);
        RenderOptions options;
        options.samples_per_pixel = 8192;
        options.seed = 1;
        s_reference = new Image(path_trace_with_stats(*s_geometry, options).image);
    }
    static void TearDownTestSuite() {
        delete s_reference;
        delete s_geometry;
        delete s_scene;
    }
    /// relMSE averaged over three renders with seeds other than the reference's.
    static double error_at(int spp, SamplerKind kind) {
        RenderOptions options;
        options.samples_per_pixel = spp;
        options.sampler = kind;
        double sum = 0.0;
        for (std::uint64_t seed : {2, 3, 4}) {
            options.seed = seed;
            sum += rel_mse(path_trace_with_stats(*s_geometry, options).image, *s_reference);
        }
        return sum / 3.0;
    }

    static mesh::Scene* s_scene;
    static SceneGeometry* s_geometry;
    static Image* s_reference;
};
mesh::Scene* Convergence::s_scene = nullptr;
SceneGeometry* Convergence::s_geometry = nullptr;
Image* Convergence::s_reference = nullptr;

TEST_F(Convergence, IndependentSamplingErrorFallsLikeOneOverSpp) {
    const double e16 = error_at(16, SamplerKind::independent) * 16;
    const double e64 = error_at(64, SamplerKind::independent) * 64;
    const double e256 = error_at(256, SamplerKind::independent) * 256;
    RecordProperty("relmse_times_spp",
                   std::to_string(e16) + " " + std::to_string(e64) + " " + std::to_string(e256));
    EXPECT_GT(e64 / e16, 0.5);
    EXPECT_LT(e64 / e16, 2.0);
    EXPECT_GT(e256 / e16, 0.5);
    EXPECT_LT(e256 / e16, 2.0);
}

TEST_F(Convergence, SobolSamplingErrorFallsAtLeastLikeOneOverSpp) {
    // Owen-scrambled Sobol' converges at least as fast as 1 / spp (faster on smooth parts), and
    // never worse than independent sampling at the same spp.
    const double e16 = error_at(16, SamplerKind::sobol) * 16;
    const double e64 = error_at(64, SamplerKind::sobol) * 64;
    const double e256 = error_at(256, SamplerKind::sobol) * 256;
    RecordProperty("relmse_times_spp",
                   std::to_string(e16) + " " + std::to_string(e64) + " " + std::to_string(e256));
    EXPECT_LT(e64 / e16, 2.0);
    EXPECT_LT(e256 / e16, 2.0);
    EXPECT_GT(e256 / e16, 0.1) << "suspiciously fast: is the reference the same render?";
    EXPECT_LT(e256, 1.1 * error_at(256, SamplerKind::independent) * 256);
}

}  // namespace
}  // namespace radbake::whitted
