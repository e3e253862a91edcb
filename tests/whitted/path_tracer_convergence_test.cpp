// Convergence of the path tracer without a reference image: for an unbiased estimator the mean
// squared difference of two renders with independent seeds is twice its variance, which falls
// like 1 / spp. The slope of log(difference) against log(spp), fitted over five sample counts,
// is -1 for independent sampling and at most -1 (faster where the image is smooth) for
// Owen-scrambled Sobol'.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sanitized.h"
#include "tests/whitted/scene_fixtures.h"
#include "whitted/path_tracer.h"

namespace radbake::whitted {
namespace {

double mean_squared_difference(const Image& x, const Image& y) {
    double sum = 0.0;
    for (std::size_t p = 0; p < x.pixels.size(); ++p) {
        for (int c = 0; c < 3; ++c) {
            const double d = static_cast<double>(x.pixels[p][c]) - y.pixels[p][c];
            sum += d * d;
        }
    }
    return sum / (3.0 * static_cast<double>(x.pixels.size()));
}

/// Least-squares slope of log(y) against log(x).
double log_log_slope(const std::vector<double>& x, const std::vector<double>& y) {
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        mx += std::log(x[i]);
        my += std::log(y[i]);
    }
    mx /= static_cast<double>(x.size());
    my /= static_cast<double>(x.size());
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        sxy += (std::log(x[i]) - mx) * (std::log(y[i]) - my);
        sxx += (std::log(x[i]) - mx) * (std::log(x[i]) - mx);
    }
    return sxy / sxx;
}

class Convergence : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        // The Cornell box seen slightly from above so that the lamp is out of view: pixels on
        // its edge have a heavy-tailed error at low spp that would make the statistic erratic.
        s_scene = new mesh::Scene(test::cornell_box(24, 24));
        s_scene->camera.look_at = Point3(278, 180, 0);
        s_geometry = new SceneGeometry(*s_scene);
    }
    static void TearDownTestSuite() {
        delete s_geometry;
        delete s_scene;
    }
    /// Mean squared difference of renders with seeds (2, 3), (4, 5) and (6, 7), averaged.
    static double difference_at(int spp, SamplerKind kind) {
        RenderOptions options;
        options.samples_per_pixel = spp;
        options.sampler = kind;
        double sum = 0.0;
        for (std::uint64_t seed : {2, 4, 6}) {
            options.seed = seed;
            const Image a = path_trace_with_stats(*s_geometry, options).image;
            options.seed = seed + 1;
            sum += mean_squared_difference(a, path_trace_with_stats(*s_geometry, options).image);
        }
        return sum / 3.0;
    }
    static double slope(SamplerKind kind, std::vector<double>& differences) {
        const std::vector<double> spp = {16, 32, 64, 128, 256};
        for (const double n : spp) differences.push_back(difference_at(static_cast<int>(n), kind));
        return log_log_slope(spp, differences);
    }

    static mesh::Scene* s_scene;
    static SceneGeometry* s_geometry;
};
mesh::Scene* Convergence::s_scene = nullptr;
SceneGeometry* Convergence::s_geometry = nullptr;

std::string listed(const std::vector<double>& v) {
    std::string s;
    for (const double x : v) s += std::to_string(x) + " ";
    return s;
}

TEST_F(Convergence, IndependentSamplingErrorFallsLikeOneOverSpp) {
    RADBAKE_SKIP_WHEN_SANITIZED();
    std::vector<double> differences;
    const double s = slope(SamplerKind::independent, differences);
    RecordProperty("slope", std::to_string(s));
    RecordProperty("differences", listed(differences));
    EXPECT_GT(differences.back(), 0.0);
    EXPECT_NEAR(s, -1.0, 0.15) << listed(differences);
}

TEST_F(Convergence, SobolSamplingErrorFallsAtLeastLikeOneOverSpp) {
    RADBAKE_SKIP_WHEN_SANITIZED();
    std::vector<double> sobol, independent;
    const double s = slope(SamplerKind::sobol, sobol);
    RecordProperty("slope", std::to_string(s));
    RecordProperty("differences", listed(sobol));
    EXPECT_GT(sobol.back(), 0.0);
    EXPECT_LT(s, -0.85) << listed(sobol);
    EXPECT_GT(s, -3.0) << "suspiciously fast: are the two renders of a pair the same?";
    // Never worse than independent sampling at the same spp.
    EXPECT_LT(sobol.back(), 1.1 * difference_at(256, SamplerKind::independent));
}

}  // namespace
}  // namespace radbake::whitted
