#include "radiosity/links.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include "mesh/random.h"
#include "mesh/sampling.h"
#include "radiosity/form_factors.h"

namespace radbake::radiosity {
namespace {

constexpr std::uint64_t k_stream_links = 11;

/// A point of node `id` in stratum `cell` of `count`: elements are stratified over their
/// triangle, clusters over their faces' cumulative area (which face) and randomly inside it.
SurfacePoint stratified_point(const Hierarchy& h, std::uint32_t id, int cell, int m, Rng& rng) {
    if (h.node(id).kind == NodeKind::element) {
        const Vec2 u = jittered_cell(cell, m, rng);
        return h.sample(id, 0.0f, u.x(), u.y());
    }
    const float u0 = std::min(
        (static_cast<float>(cell) + rng.uniform()) / static_cast<float>(m * m), 0x1.fffffep-1f);
    const float u1 = rng.uniform(), u2 = rng.uniform();
    return h.sample(id, u0, u1, u2);
}

/// Fraction of the area of triangle (a, b, c) in the half-space (p - x) . n >= 0.
float area_fraction_above(const Point3& x, const Vec3& n, const Point3& a, const Point3& b,
                          const Point3& c) {
    const std::array<Point3, 3> tri{a, b, c};
    std::array<Point3, 4> poly;
    int count = 0;
    for (int i = 0; i < 3; ++i) {
        const Point3& p = tri[static_cast<std::size_t>(i)];
        const Point3& q = tri[static_cast<std::size_t>((i + 1) % 3)];
        const float hp = (p - x).dot(n), hq = (q - x).dot(n);
        if (hp >= 0) poly[static_cast<std::size_t>(count++)] = p;
        if ((hp >= 0) != (hq >= 0))
            poly[static_cast<std::size_t>(count++)] = p + (hp / (hp - hq)) * (q - p);
    }
    if (count < 3) return 0.0f;
    Vec3 sum = Vec3::Zero();
    for (int i = 1; i + 1 < count; ++i)
        sum += (poly[static_cast<std::size_t>(i)] - poly[0])
                   .cross(poly[static_cast<std::size_t>(i + 1)] - poly[0]);
    const float whole = (b - a).cross(c - a).norm();
    return whole > 0 ? std::min(1.0f, sum.norm() / whole) : 0.0f;
}

}  // namespace

std::vector<Link> LinkEstimator::evaluate(std::uint32_t a, std::uint32_t b, int samples,
                                          std::uint64_t& shadow_rays, int pass) const {
    const Node& na = m_h.node(a);
    const Node& nb = m_h.node(b);
    // The coefficient is measured at the points of `s` towards `o`; exactly (point to triangle)
    // when `o` is an element: the smaller of two elements, or the element facing a cluster.
    std::uint32_t s = a, o = b;
    bool analytic = false;
    if (na.kind == NodeKind::element && nb.kind == NodeKind::element) {
        // Sampled on the smaller: the exact factor integrates over the larger, which keeps
        // the variance low where the two touch.
        analytic = true;
        if (na.area > nb.area) std::swap(s, o);
    } else if (na.kind == NodeKind::element) {
        analytic = true;
        std::swap(s, o);
    } else if (nb.kind == NodeKind::element) {
        analytic = true;
    }
    const Node& ns = m_h.node(s);
    const Node& no = m_h.node(o);
    const auto& pos = m_h.positions();
    const Point3 o0 = pos[no.vertices[0]], o1 = pos[no.vertices[1]], o2 = pos[no.vertices[2]];

    int m = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(samples))));
    const int count = m * m;
    Rng rng(m_seed, k_stream_links + 16 * std::uint64_t(pass),
            hash_key(std::min(a, b), std::max(a, b)));
    // Per-thread buffers, reused from link to link (they hold nothing between calls).
    thread_local std::vector<int> perm;
    shuffle_strata(perm, count, rng);

    struct Sample {
        float at_s = 0, at_o = 0;  ///< unoccluded coefficient at the s point, at the o point
        std::uint8_t bin = 0;
        bool traced = false;
    };
    thread_local std::vector<Sample> values;
    thread_local std::vector<Ray> rays;
    thread_local std::vector<std::uint8_t> blocked;
    values.assign(static_cast<std::size_t>(count), Sample{});
    rays.clear();
    const float area_s = ns.area, area_o = no.area;
    const float inv_count = 1.0f / static_cast<float>(count);
    for (int k = 0; k < count; ++k) {
        const SurfacePoint x = stratified_point(m_h, s, k, m, rng);
        const SurfacePoint y = stratified_point(m_h, o, perm[static_cast<std::size_t>(k)], m, rng);
        const Vec3 d = y.position - x.position;
        const float r2 = d.squaredNorm();
        if (!(r2 > 0.0f)) continue;
        const float r = std::sqrt(r2);
        const float cx = x.normal.dot(d) / r, cy = -y.normal.dot(d) / r;
        if (std::fabs(cx) < 1e-6f || std::fabs(cy) < 1e-6f) continue;  // in each other's plane
        const Vec3 nx = cx > 0 ? x.normal : Vec3(-x.normal);
        const Vec3 ny = cy > 0 ? y.normal : Vec3(-y.normal);
        const std::uint8_t side_x = ns.planar() ? (cx > 0 ? k_front : k_back) : k_both;
        const std::uint8_t side_y = no.planar() ? (cy > 0 ? k_front : k_back) : k_both;
        const float g = std::fabs(cx) * std::fabs(cy) / k_pi;
        Sample& v = values[static_cast<std::size_t>(k)];
        // One-point estimates of the coefficient at each end, kept finite for touching nodes
        // by the area of the other end (the disc approximation's r^2 + A / pi).
        // The side of x is the one facing y, so the exact factor of the part of o on that side is
        // divided by the chance that y falls in that part: unbiased where o crosses the plane
        // of x (a wall rising past a lamp's plane is seen by the lamp's front below the plane
        // and by its back above it).
        if (analytic) {
            const float part = area_fraction_above(x.position, nx, o0, o1, o2);
            v.at_s =
                part > 0
                    ? static_cast<float>(point_triangle_form_factor(x.position, nx, o0, o1, o2)) /
                          part
                    : 0.0f;
        } else {
            v.at_s = area_o * g / (r2 + area_o * inv_count / k_pi);
        }
        v.at_o = area_s * g / (r2 + area_s * inv_count / k_pi);
        v.bin = static_cast<std::uint8_t>(3 * side_x + side_y);
        v.traced = true;
        const Point3 from = offset_ray_origin(x.position, nx);
        const Point3 to = offset_ray_origin(y.position, ny);
        // Stop short of the target: offsets near a zero coordinate are tiny (Waechter and
        // Binder's float_scale), and a floor at y = 0 was found at t = 1 on most rays from a
        // lamp half a metre above it.
        rays.push_back(Ray{from, to - from, 0.0f, k_shadow_t_far});
    }
    blocked.resize(rays.size());
    if (!rays.empty()) m_rays.occluded(rays, blocked);
    shadow_rays += rays.size();

    std::array<double, 9> bins{};
    float min_s = k_infinity, max_s = 0, min_o = k_infinity, max_o = 0;
    std::size_t next = 0;
    std::size_t first_traced = std::size_t(count);
    for (int k = 0; k < count; ++k) {
        if (values[static_cast<std::size_t>(k)].traced && first_traced == std::size_t(count))
            first_traced = static_cast<std::size_t>(k);
        Sample& v = values[static_cast<std::size_t>(k)];
        if (v.traced && blocked[next++]) v.at_s = v.at_o = 0;
        bins[v.bin] += v.at_s;
        min_s = std::min(min_s, v.at_s);
        max_s = std::max(max_s, v.at_s);
        min_o = std::min(min_o, v.at_o);
        max_o = std::max(max_o, v.at_o);
    }
    // Planar ends average over one side, volume clusters over both (twice their area).
    const float per_side_s = area_s / m_h.side_area(s), per_side_o = area_o / m_h.side_area(o);
    Link link;
    link.a = s;
    link.b = o;
    link.spread_a = (max_s - min_s) * per_side_s;
    link.spread_b = (max_o - min_o) * per_side_o;
    // One link per pair of sides that saw each other (two where a node crosses the other's
    // plane: a floor element under the plane of a block's face sees its front from one part
    // and its back from the other).
    std::vector<Link> out;
    for (std::size_t i = 0; i < bins.size(); ++i) {
        if (!(bins[i] > 0)) continue;
        link.side_a = static_cast<std::uint8_t>(i / 3);
        link.side_b = static_cast<std::uint8_t>(i % 3);
        link.f_ab = static_cast<float>(bins[i] * inv_count) * per_side_s;
        out.push_back(link);
    }
    // Pairs that face each other but whose samples were all occluded keep a zero link: dropping
    // them would make the estimate depend on its own samples (the second pass estimates them
    // afresh), and measured the Cornell box several percent dark.
    if (out.empty() && first_traced < std::size_t(count)) {
        link.side_a = static_cast<std::uint8_t>(values[first_traced].bin / 3);
        link.side_b = static_cast<std::uint8_t>(values[first_traced].bin % 3);
        link.f_ab = 0;
        out.push_back(link);
    }
    return out;
}

}  // namespace radbake::radiosity
