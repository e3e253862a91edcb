#include "mesh/sampling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mesh/random.h"
#include "tests/whitted/chi_square.h"

namespace radbake {
namespace {

constexpr int k_samples = 200000;
// Four chi-square tests here; together they may fail by chance with probability 1%.
const double k_alpha = test::sidak_alpha(0.01, 4);

Vec2 next_pair(Rng& rng) {
    const float a = rng.uniform();
    return Vec2(a, rng.uniform());
}

// Bins directions by (z, phi) on a regular grid; `expected(z0, z1)` is the probability of the
// band z in [z0, z1) (all densities tested here are independent of phi).
template <class Warp, class Band>
test::ChiSquareResult direction_test(Warp warp, Band band, float z_min, int z_bins, int phi_bins,
                                     std::uint64_t seed) {
    std::vector<double> observed(static_cast<std::size_t>(z_bins * phi_bins), 0.0);
    std::vector<double> expected(observed.size(), 0.0);
    Rng rng(seed);
    for (int i = 0; i < k_samples; ++i) {
        const Vec3 d = warp(next_pair(rng));
        EXPECT_NEAR(d.norm(), 1.0f, 1e-4f);
        const float phi = std::atan2(d.y(), d.x()) + k_pi;
        int zi = static_cast<int>((d.z() - z_min) / (1.0f - z_min) * z_bins);
        int pi = static_cast<int>(phi / (2.0f * k_pi) * phi_bins);
        zi = std::clamp(zi, 0, z_bins - 1);
        pi = std::clamp(pi, 0, phi_bins - 1);
        observed[static_cast<std::size_t>(zi * phi_bins + pi)] += 1.0;
    }
    for (int zi = 0; zi < z_bins; ++zi) {
        const double z0 = z_min + (1.0 - z_min) * zi / z_bins;
        const double z1 = z_min + (1.0 - z_min) * (zi + 1) / z_bins;
        for (int pi = 0; pi < phi_bins; ++pi) {
            expected[static_cast<std::size_t>(zi * phi_bins + pi)] =
                k_samples * band(z0, z1) / phi_bins;
        }
    }
    return test::chi_square(observed, expected);
}

TEST(Sampling, CosineHemisphereFitsItsDensity) {
    // P(z0 <= cos theta < z1) = integral of (cos / pi) over the band = z1^2 - z0^2.
    const auto r = direction_test(
        sample_cosine_hemisphere, [](double z0, double z1) { return z1 * z1 - z0 * z0; }, 0.0f, 20,
        40, 11);
    EXPECT_GT(r.p_value, k_alpha) << "chi2 " << r.statistic << " dof " << r.degrees_of_freedom;
    EXPECT_EQ(r.impossible, 0.0);
}

TEST(Sampling, CosineHemispherePdfMatchesNormalisedDensity) {
    // The density integrates to one: estimate its integral with uniformly chosen directions.
    Rng rng(5);
    double integral = 0.0;
    constexpr int n = 100000;
    for (int i = 0; i < n; ++i) {
        const Vec3 w = sample_uniform_sphere(next_pair(rng));
        integral += cosine_hemisphere_pdf(w.z()) / k_uniform_sphere_pdf;
    }
    EXPECT_NEAR(integral / n, 1.0, 0.01);
}

TEST(Sampling, UniformSphereFitsItsDensity) {
    const auto r = direction_test(
        sample_uniform_sphere, [](double z0, double z1) { return (z1 - z0) / 2.0; }, -1.0f, 20, 40,
        12);
    EXPECT_GT(r.p_value, k_alpha) << "chi2 " << r.statistic << " dof " << r.degrees_of_freedom;
}

TEST(Sampling, QuarterPiSineAndCosineAreWithinTwoUlps) {
    // The concentric map's polynomials against the double-precision functions, on a fine grid
    // of [-pi/4, pi/4] and at its ends.
    constexpr int n = 200001;
    for (int i = 0; i < n; ++i) {
        const float x = std::fmin(k_pi / 4.0f, -k_pi / 4.0f + (k_pi / 2.0f) * i / (n - 1));
        const Vec2 sc = sin_cos_quarter_pi(x);
        const double s = std::sin(static_cast<double>(x)), c = std::cos(static_cast<double>(x));
        const double ulp_s = std::nextafter(std::fabs(static_cast<float>(s)), 1.0f) -
                             std::fabs(static_cast<float>(s));
        const double ulp_c = std::nextafter(static_cast<float>(c), 2.0f) - static_cast<float>(c);
        ASSERT_LE(std::fabs(sc.x() - s), 2.0 * ulp_s + 1e-45) << "sin at " << x;
        ASSERT_LE(std::fabs(sc.y() - c), 2.0 * ulp_c) << "cos at " << x;
    }
}

TEST(Sampling, ConcentricDiskIsUniformInArea) {
    // Bins in (r^2, angle): uniform area density makes both uniform.
    constexpr int rb = 16, ab = 32;
    std::vector<double> observed(rb * ab, 0.0), expected(rb * ab, k_samples / double(rb * ab));
    Rng rng(13);
    for (int i = 0; i < k_samples; ++i) {
        const Vec2 p = sample_concentric_disk(next_pair(rng));
        ASSERT_LE(p.squaredNorm(), 1.0f + 1e-5f);
        const int ri = std::min(rb - 1, static_cast<int>(p.squaredNorm() * rb));
        const float a = std::atan2(p.y(), p.x()) + k_pi;
        const int ai = std::clamp(static_cast<int>(a / (2 * k_pi) * ab), 0, ab - 1);
        observed[static_cast<std::size_t>(ri * ab + ai)] += 1.0;
    }
    const auto r = test::chi_square(observed, expected);
    EXPECT_GT(r.p_value, k_alpha) << "chi2 " << r.statistic << " dof " << r.degrees_of_freedom;
}

TEST(Sampling, TriangleIsUniformInArea) {
    // In barycentrics (b1, b2) the triangle is {b1, b2 >= 0, b1 + b2 <= 1}; a uniform density
    // there is uniform on any triangle (affine maps keep area ratios). An n x n grid cut by the
    // diagonal has whole cells inside, outside, and half cells on it.
    constexpr int n = 24;
    std::vector<double> observed(n * n, 0.0), expected(n * n, 0.0);
    Rng rng(14);
    const Point3 v0(1, 2, 3), v1(4, -1, 2), v2(0, 5, -2);
    for (int i = 0; i < k_samples; ++i) {
        const auto b = sample_triangle(next_pair(rng));
        ASSERT_NEAR(b[0] + b[1] + b[2], 1.0f, 1e-5f);
        ASSERT_GE(b[0], -1e-6f);
        ASSERT_GE(b[2], -1e-6f);
        // Recover (b1, b2) from the point, as a user of the warp would see it.
        const Point3 p = b[0] * v0 + b[1] * v1 + b[2] * v2;
        const Vec3 e1 = v1 - v0, e2 = v2 - v0, d = p - v0;
        const float d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2);
        const float d1 = d.dot(e1), d2 = d.dot(e2), det = d11 * d22 - d12 * d12;
        const float b1 = (d22 * d1 - d12 * d2) / det, b2 = (d11 * d2 - d12 * d1) / det;
        const int x = std::clamp(static_cast<int>(b1 * n), 0, n - 1);
        const int y = std::clamp(static_cast<int>(b2 * n), 0, n - 1);
        observed[static_cast<std::size_t>(y * n + x)] += 1.0;
    }
    const double cell = 1.0 / (n * n) / 0.5;  // cell area over triangle area
    for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
            const double share = x + y + 2 <= n ? 1.0 : (x + y + 1 == n ? 0.5 : 0.0);
            expected[static_cast<std::size_t>(y * n + x)] = k_samples * cell * share;
        }
    }
    const auto r = test::chi_square(observed, expected);
    EXPECT_GT(r.p_value, k_alpha) << "chi2 " << r.statistic << " dof " << r.degrees_of_freedom;
    EXPECT_EQ(r.impossible, 0.0);
}

TEST(Sampling, ChiSquareRejectsAWrongDensity) {
    // The test itself must have power: uniform hemisphere samples judged as cosine-weighted.
    const auto r = direction_test(
        [](const Vec2& u) {
            Vec3 d = sample_uniform_sphere(u);
            d.z() = std::fabs(d.z());
            return d;
        },
        [](double z0, double z1) { return z1 * z1 - z0 * z0; }, 0.0f, 20, 40, 15);
    EXPECT_LT(r.p_value, 1e-6);
}

TEST(Sampling, FrameIsOrthonormalAndRightHanded) {
    Rng rng(16);
    for (int i = 0; i < 1000; ++i) {
        const Vec3 n = sample_uniform_sphere(next_pair(rng));
        const Frame f = Frame::from_normal(n);
        EXPECT_NEAR(f.s.norm(), 1.0f, 1e-5f);
        EXPECT_NEAR(f.t.norm(), 1.0f, 1e-5f);
        EXPECT_NEAR(f.s.dot(f.t), 0.0f, 1e-5f);
        EXPECT_NEAR(f.s.dot(n), 0.0f, 1e-5f);
        EXPECT_NEAR((f.s.cross(f.t) - n).norm(), 0.0f, 1e-4f);
        const Vec3 v(0.3f, -0.5f, 0.8f);
        EXPECT_NEAR((f.to_local(f.to_world(v)) - v).norm(), 0.0f, 1e-5f);
    }
}

TEST(Strata, EachCellGetsItsPointAndThePairingIsAPermutation) {
    EXPECT_EQ(strata_side(0), 0);
    EXPECT_EQ(strata_side(1), 1);
    EXPECT_EQ(strata_side(15), 3);
    EXPECT_EQ(strata_side(16), 4);
    EXPECT_EQ(strata_side(2147483647), 46340);  // 46341^2 overflows int: computed in 64 bits
    Rng rng(7, 1, 2);
    const int m = 5;
    for (int cell = 0; cell < m * m; ++cell) {
        for (int k = 0; k < 20; ++k) {
            const Vec2 u = jittered_cell(cell, m, rng);
            EXPECT_EQ(static_cast<int>(u.x() * m), cell % m);
            EXPECT_EQ(static_cast<int>(u.y() * m), cell / m);
        }
    }
    // Past the m^2 strata a sample is plain uniform, in [0, 1)^2.
    const Vec2 extra = stratified_sample(0, 30, m, rng);
    EXPECT_TRUE(extra.x() >= 0 && extra.x() < 1 && extra.y() >= 0 && extra.y() < 1);
    std::vector<int> perm;
    shuffle_strata(perm, 1000, rng);
    std::vector<int> sorted = perm;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < 1000; ++i) ASSERT_EQ(sorted[static_cast<std::size_t>(i)], i);
    int fixed = 0;
    for (int i = 0; i < 1000; ++i) fixed += perm[static_cast<std::size_t>(i)] == i;
    EXPECT_LT(fixed, 8);  // a random permutation has one fixed point on average
}

}  // namespace
}  // namespace radbake
