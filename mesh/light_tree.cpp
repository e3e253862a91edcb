#include "mesh/light_tree.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mesh/emitters.h"

namespace radbake::mesh {
namespace {

float sin_from_cos(float c) { return std::sqrt(std::max(0.0f, 1.0f - c * c)); }

/// Bounds of one emitter: its box, and its normal's cone (a sphere's normals point everywhere).
LightBounds emitter_bounds(const Emitter& e, double power) {
    LightBounds b;
    b.power = power;
    b.cos_theta_e = 0.0f;  // diffuse: emits up to 90 degrees from its normal
    if (e.shape == Emitter::Shape::triangle) {
        b.lo = e.p0.cwiseMin(e.p1).cwiseMin(e.p2);
        b.hi = e.p0.cwiseMax(e.p1).cwiseMax(e.p2);
        b.axis = e.normal;
        b.cos_theta_o = 1.0f;
    } else {
        b.lo = e.center - Vec3::Constant(e.radius);
        b.hi = e.center + Vec3::Constant(e.radius);
        b.cos_theta_o = -1.0f;
    }
    return b;
}

}  // namespace

LightCone::LightCone(const LightBounds& b)
    : centre(0.5f * (b.lo + b.hi)),
      radius2(0.25f * (b.hi - b.lo).squaredNorm()),
      axis(b.axis),
      cos_theta_o(b.cos_theta_o),
      sin_theta_o(sin_from_cos(b.cos_theta_o)),
      cos_theta_e(b.cos_theta_e),
      power(static_cast<float>(b.power)) {
    radius = std::sqrt(radius2);
}

float LightCone::importance(const Point3& p, const Vec3& n) const {
    const Vec3 from_centre = p - centre;
    const float d2 = from_centre.squaredNorm();
    // Inside the bounding sphere light may come from anywhere and leave at any angle.
    if (!(d2 > radius2)) return power / radius2;
    // The cone of directions from p that meets the bounding sphere: half-angle theta_b.
    const float inv_d = 1.0f / std::sqrt(d2);
    const float sin_b = radius * inv_d;
    const float cos_b = std::sqrt(1.0f - sin_b * sin_b);
    const Vec3 w = from_centre * inv_d;  // from the centre to p
    // The smallest angle between an emitting normal and a direction to p: theta_w (axis to
    // p) less theta_o (the normals' spread) less theta_b (the sphere's extent), at least 0.
    float cos_emit = 1.0f;
    const float cos_w = axis.dot(w);
    if (cos_w < cos_theta_o) {  // theta_w > theta_o
        const float sin_w = sin_from_cos(cos_w);
        const float cos_x = cos_w * cos_theta_o + sin_w * sin_theta_o;
        const float sin_x = sin_w * cos_theta_o - cos_w * sin_theta_o;
        if (cos_x < cos_b) cos_emit = cos_x * cos_b + sin_x * sin_b;  // theta_x > theta_b
    }
    if (cos_emit <= cos_theta_e) return 0.0f;
    // At the receiver: the smallest angle between n and a direction into the sphere.
    float cos_receive = 1.0f;
    const float cos_i = -w.dot(n);
    if (cos_i < cos_b) {
        const float sin_i = sin_from_cos(cos_i);
        cos_receive = cos_i * cos_b + sin_i * sin_b;
        if (cos_receive <= 0.0f) return 0.0f;
    }
    return power * cos_emit * cos_receive * (inv_d * inv_d);
}

LightBounds merge(const LightBounds& a, const LightBounds& b) {
    if (!(a.power > 0.0)) return b;
    if (!(b.power > 0.0)) return a;
    LightBounds m;
    m.lo = a.lo.cwiseMin(b.lo);
    m.hi = a.hi.cwiseMax(b.hi);
    m.power = a.power + b.power;
    m.cos_theta_e = std::min(a.cos_theta_e, b.cos_theta_e);
    // The cone around both normal cones (pbrt-v4's Union of DirectionCones).
    const float theta_a = std::acos(std::clamp(a.cos_theta_o, -1.0f, 1.0f));
    const float theta_b = std::acos(std::clamp(b.cos_theta_o, -1.0f, 1.0f));
    const float theta_d = std::acos(std::clamp(a.axis.dot(b.axis), -1.0f, 1.0f));
    if (std::min(theta_d + theta_b, k_pi) <= theta_a) {
        m.axis = a.axis;
        m.cos_theta_o = a.cos_theta_o;
        return m;
    }
    if (std::min(theta_d + theta_a, k_pi) <= theta_b) {
        m.axis = b.axis;
        m.cos_theta_o = b.cos_theta_o;
        return m;
    }
    const float theta_o = 0.5f * (theta_a + theta_d + theta_b);
    const Vec3 k = a.axis.cross(b.axis);
    if (theta_o >= k_pi || !(k.squaredNorm() > 0.0f)) {
        m.cos_theta_o = -1.0f;
        return m;
    }
    // Turn a's axis towards b's by theta_o - theta_a about their common perpendicular.
    const float turn = theta_o - theta_a;
    const Vec3 k_unit = unit_vector(k);
    m.axis = unit_vector(std::cos(turn) * a.axis + std::sin(turn) * k_unit.cross(a.axis));
    m.cos_theta_o = std::cos(theta_o);
    return m;
}

LightTree::LightTree(std::span<const Emitter> emitters, std::span<const double> power) {
    std::vector<LightBounds> leaves(emitters.size());
    std::vector<std::uint32_t> order;
    for (std::size_t i = 0; i < emitters.size(); ++i) {
        leaves[i] = emitter_bounds(emitters[i], power[i]);
        if (power[i] > 0.0) order.push_back(static_cast<std::uint32_t>(i));
    }
    m_trail.assign(emitters.size(), 0);
    m_depth.assign(emitters.size(), -1);
    if (order.empty()) return;
    m_nodes.reserve(2 * order.size() - 1);
    m_bounds.reserve(2 * order.size() - 1);
    build(order, leaves, 0, 0);
    for (std::size_t i = 0; i < m_nodes.size(); ++i) m_nodes[i].cone = LightCone(m_bounds[i]);
    m_bounds = {};
}

std::uint32_t LightTree::build(std::span<std::uint32_t> order, std::span<const LightBounds> leaves,
                               std::uint64_t trail, int depth) {
    const auto node = static_cast<std::uint32_t>(m_nodes.size());
    m_nodes.emplace_back();
    m_bounds.emplace_back();
    if (order.size() == 1) {
        const std::uint32_t e = order[0];
        m_bounds[node] = leaves[e];
        m_nodes[node].index = e;
        m_nodes[node].leaf = true;
        m_trail[e] = trail;
        m_depth[e] = depth;
        return node;
    }
    // Split at the median centroid along the widest axis of the centroids; ties by index, so
    // the tree depends on the scene alone. Depth stays within log2 of the emitter count.
    constexpr float k_inf = std::numeric_limits<float>::infinity();
    Point3 lo = Point3::Constant(k_inf), hi = Point3::Constant(-k_inf);
    for (const std::uint32_t e : order) {
        const Point3 c = 0.5f * (leaves[e].lo + leaves[e].hi);
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const std::size_t half = order.size() / 2;
    std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(half), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) {
                         const float ca = leaves[a].lo[axis] + leaves[a].hi[axis];
                         const float cb = leaves[b].lo[axis] + leaves[b].hi[axis];
                         return ca < cb || (ca == cb && a < b);
                     });
    build(order.first(half), leaves, trail, depth + 1);
    const std::uint32_t second =
        build(order.subspan(half), leaves, trail | (std::uint64_t{1} << depth), depth + 1);
    m_nodes[node].index = second;
    m_bounds[node] = merge(m_bounds[node + 1], m_bounds[second]);
    return node;
}

float LightTree::first_share(std::uint32_t node, const Point3& p, const Vec3& n) const {
    const float a = m_nodes[node + 1].cone.importance(p, n);
    const float b = m_nodes[m_nodes[node].index].cone.importance(p, n);
    if (!(a + b > 0.0f)) return -1.0f;
    return a / (a + b);
}

std::optional<LightChoice> LightTree::choose(const Point3& p, const Vec3& n, float u) const {
    if (m_nodes.empty()) return std::nullopt;
    std::uint32_t node = 0;
    float probability = 1.0f;
    while (!m_nodes[node].leaf) {
        const float share = first_share(node, p, n);
        if (share < 0.0f) return std::nullopt;
        if (u < share) {
            u = std::min(u / share, 0x1.fffffep-1f);
            probability *= share;
            node = node + 1;
        } else {
            u = std::min((u - share) / (1.0f - share), 0x1.fffffep-1f);
            probability *= 1.0f - share;
            node = m_nodes[node].index;
        }
    }
    // A lone emitter is chosen only where it can light p, as a child would be.
    if (node == 0 && !(m_nodes[0].cone.importance(p, n) > 0.0f)) return std::nullopt;
    if (!(probability > 0.0f)) return std::nullopt;
    return LightChoice{m_nodes[node].index, probability, u};
}

float LightTree::probability(const Point3& p, const Vec3& n, std::uint32_t emitter) const {
    if (emitter >= m_depth.size() || m_depth[emitter] < 0) return 0.0f;
    if (m_nodes.size() == 1) return m_nodes[0].cone.importance(p, n) > 0.0f ? 1.0f : 0.0f;
    std::uint32_t node = 0;
    float probability = 1.0f;
    for (int d = 0; d < m_depth[emitter]; ++d) {
        const float share = first_share(node, p, n);
        if (share < 0.0f) return 0.0f;
        if ((m_trail[emitter] >> d) & 1u) {
            probability *= 1.0f - share;
            node = m_nodes[node].index;
        } else {
            probability *= share;
            node = node + 1;
        }
    }
    return probability;
}

}  // namespace radbake::mesh
