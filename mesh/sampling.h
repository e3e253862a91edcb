#pragma once
// Warps from the unit square to the shapes radbake samples, with their densities, and the
// jittered strata of the bake's point pairs. Shared by every layer; every warp has a chi-square
// test in tests/mesh/sampling_test.cpp. (The renderers' pixel samples are whitted/sampler.h's.)
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

#include "mesh/math.h"
#include "mesh/random.h"

namespace radbake {

/// Right-handed orthonormal basis around a unit normal n (Duff et al. 2017, "Building an
/// Orthonormal Basis, Revisited"): local (x, y, z) maps to world x s + y t + z n.
struct Frame {
    Vec3 s, t, n;

    static Frame from_normal(const Vec3& n) {
        const float sign = std::copysign(1.0f, n.z());
        const float a = -1.0f / (sign + n.z());
        const float b = n.x() * n.y() * a;
        return Frame{Vec3(1.0f + sign * n.x() * n.x() * a, sign * b, -sign * n.x()),
                     Vec3(b, sign + n.y() * n.y() * a, -n.y()), n};
    }
    Vec3 to_world(const Vec3& v) const { return v.x() * s + v.y() * t + v.z() * n; }
    Vec3 to_local(const Vec3& v) const { return Vec3(v.dot(s), v.dot(t), v.dot(n)); }
};

/// sin(x) and cos(x) for |x| <= pi/4 by their Taylor polynomials to x^9 and x^10, within 1.2
/// float ulps of the true values there: inline, where a libm call costs as much as the rest of
/// a BSDF sample.
inline Vec2 sin_cos_quarter_pi(float x) {
    const float x2 = x * x;
    const float sin =
        x * (1.0f + x2 * (-1.0f / 6.0f +
                          x2 * (1.0f / 120.0f + x2 * (-1.0f / 5040.0f + x2 * (1.0f / 362880.0f)))));
    const float cos =
        1.0f + x2 * (-0.5f +
                     x2 * (1.0f / 24.0f + x2 * (-1.0f / 720.0f + x2 * (1.0f / 40320.0f -
                                                                       x2 * (1.0f / 3628800.0f)))));
    return Vec2(sin, cos);
}

/// Concentric map of the square onto the unit disc (Shirley and Chiu 1997). Its angle is
/// pi/4 b/a, or pi/2 - pi/4 a/b, so sine and cosine are only needed on [-pi/4, pi/4].
inline Vec2 sample_concentric_disk(const Vec2& u) {
    const float a = 2.0f * u.x() - 1.0f, b = 2.0f * u.y() - 1.0f;
    // Which of a and b is larger is a coin toss for every sample: selects, not branches, so
    // that the processor never guesses it wrong. cos(pi/2 - y) = sin y, sin(pi/2 - y) = cos y.
    // The centre (a = b = 0, where q / r is NaN) is a select too, so that a loop over many
    // samples has no branch and vectorises (the path tracer's diffuse bounces).
    const bool wide = std::fabs(a) > std::fabs(b);
    const float r = select_branch_free(wide, a, b), q = select_branch_free(wide, b, a);
    const Vec2 sc = sin_cos_quarter_pi((k_pi / 4.0f) * (q / r));
    const bool centre = (a == 0.0f) & (b == 0.0f);
    return Vec2(select_branch_free(centre, 0.0f, r * select_branch_free(wide, sc.y(), sc.x())),
                select_branch_free(centre, 0.0f, r * select_branch_free(wide, sc.x(), sc.y())));
}

/// Power heuristic with beta = 2 (Veach 1997, eq. 9.13): the multiple-importance weight of a
/// sample from the strategy of density a, against the other strategy's density b there.
inline float power_heuristic(float a, float b) {
    const float a2 = a * a, b2 = b * b;
    return a2 / (a2 + b2);
}

/// Cosine-weighted direction about +z; density cos(theta) / pi per steradian.
inline Vec3 sample_cosine_hemisphere(const Vec2& u) {
    const Vec2 d = sample_concentric_disk(u);
    const float z2 = 1.0f - d.squaredNorm();
    const float z = std::sqrt(select_branch_free(z2 > 0.0f, z2, 0.0f));  // a select: see above
    return Vec3(d.x(), d.y(), z);
}
inline float cosine_hemisphere_pdf(float cos_theta) { return std::max(cos_theta, 0.0f) * k_inv_pi; }

/// Uniform direction on the unit sphere; density 1 / (4 pi).
inline Vec3 sample_uniform_sphere(const Vec2& u) {
    const float z = 1.0f - 2.0f * u.x();
    const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    const float phi = 2.0f * k_pi * u.y();
    return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}
inline constexpr float k_uniform_sphere_pdf = 1.0f / (4.0f * k_pi);

/// Uniform point on a triangle as barycentrics (b0, b1, b2), p = b0 v0 + b1 v1 + b2 v2;
/// density 1 / area. The square-root parameterisation keeps strata compact.
inline std::array<float, 3> sample_triangle(const Vec2& u) {
    const float su = std::sqrt(u.x());
    const float b0 = 1.0f - su;
    const float b1 = u.y() * su;
    return {b0, b1, 1.0f - b0 - b1};
}

/// The entry of an inclusive CDF (last entry 1) that u in [0, 1) falls in, and u stretched back
/// to [0, 1) within that entry's share pdf[index], so that a stratified u stays stratified within
/// each entry. cdf and pdf have one value per entry.
struct CdfPick {
    std::size_t index;
    float u;
};
/// Up to this many entries pick_in_cdf counts the entries <= u rather than bisecting.
inline constexpr std::size_t k_counted_cdf_entries = 8;
/// u stretched back to [0, 1) within an entry that starts at `low` and has share `share`.
inline float stretch_in_cdf_entry(float u, float low, float share) {
    return std::clamp((u - low) / share, 0.0f, 0x1.fffffep-1f);
}
inline CdfPick pick_in_cdf(std::span<const float> cdf, std::span<const float> pdf, float u) {
    // The entries <= u, which upper_bound finds by bisection. For a few entries (a lamp of two
    // triangles) a branch-free count: bisection's branches go by u, which no processor predicts.
    std::size_t below = 0;
    if (cdf.size() <= k_counted_cdf_entries) {
        for (const float c : cdf) below += c <= u ? 1 : 0;
    } else {
        below = static_cast<std::size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
    }
    const std::size_t i = std::min<std::size_t>(below, cdf.size() - 1);
    // A load that is always valid, then a select: no branch on i either (written as a
    // conditional index, GCC branched on it, and that branch goes by u too).
    const std::size_t previous = i - static_cast<std::size_t>(i != 0);
    const float low = select_branch_free(i != 0, cdf[previous], 0.0f);
    return {i, stretch_in_cdf_entry(u, low, pdf[i])};
}

/// Side m of the largest grid of m x m strata that n samples fill (m * m <= n); 0 when n < 1.
inline int strata_side(int n) {
    if (n < 1) return 0;
    int m = static_cast<int>(std::sqrt(static_cast<double>(n)));
    while (static_cast<std::int64_t>(m + 1) * (m + 1) <= n) ++m;
    while (static_cast<std::int64_t>(m) * m > n) --m;
    return m;
}

/// A uniform point of cell `cell` (row-major) of the m x m grid over [0, 1)^2: two draws of
/// `rng`, x then y.
inline Vec2 jittered_cell(int cell, int m, Rng& rng) {
    const float jx = rng.uniform();
    const float jy = rng.uniform();
    const float inv = 1.0f / static_cast<float>(m);
    return Vec2(std::min((static_cast<float>(cell % m) + jx) * inv, 0x1.fffffep-1f),
                std::min((static_cast<float>(cell / m) + jy) * inv, 0x1.fffffep-1f));
}

/// Sample k of a stratified set of n points with m = strata_side(n): the first m^2 fall one per
/// cell, cell `cell` (k itself, or a permutation of it); the rest are plain uniform.
inline Vec2 stratified_sample(int cell, int k, int m, Rng& rng) {
    if (k < m * m) return jittered_cell(cell, m, rng);
    const float jx = rng.uniform();
    const float jy = rng.uniform();
    return Vec2(jx, jy);
}

/// A uniformly random permutation of 0..n-1 (Fisher-Yates): it pairs the strata of one point
/// set with those of another, so a 4D integrand is not sampled on the diagonal.
inline void shuffle_strata(std::vector<int>& perm, int n, Rng& rng) {
    perm.resize(static_cast<std::size_t>(std::max(n, 0)));
    std::iota(perm.begin(), perm.end(), 0);
    for (int i = n - 1; i > 0; --i) {
        const int j = static_cast<int>(rng.next_u32() % static_cast<std::uint32_t>(i + 1));
        std::swap(perm[static_cast<std::size_t>(i)], perm[static_cast<std::size_t>(j)]);
    }
}

}  // namespace radbake
