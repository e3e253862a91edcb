#include "mesh/light_tree.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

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

/// Bounds of both: the union of the boxes, the summed power, and the smallest cone this
/// construction finds that holds both normal cones (axes unit).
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

namespace {

/// Union-find over emitters: triangles that share a corner position are one lamp.
struct Components {
    explicit Components(std::size_t n) : parent(n) {
        for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<std::uint32_t>(i);
    }
    std::uint32_t find(std::uint32_t i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
    }
    void join(std::uint32_t a, std::uint32_t b) {
        a = find(a);
        b = find(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the lowest index leads
    }
    std::vector<std::uint32_t> parent;
};

/// Each emitter's lamp: the lowest emitter index of its connected piece.
std::vector<std::uint32_t> lamp_leaders(std::span<const Emitter> emitters,
                                        std::span<const double> power) {
    Components c(emitters.size());
    std::map<std::array<float, 3>, std::uint32_t> corner_owner;
    for (std::size_t i = 0; i < emitters.size(); ++i) {
        const Emitter& e = emitters[i];
        if (e.shape != Emitter::Shape::triangle || !(power[i] > 0.0)) continue;
        for (const Point3* corner : {&e.p0, &e.p1, &e.p2}) {
            const std::array<float, 3> key{corner->x(), corner->y(), corner->z()};
            const auto [it, added] = corner_owner.emplace(key, static_cast<std::uint32_t>(i));
            if (!added) c.join(it->second, static_cast<std::uint32_t>(i));
        }
    }
    std::vector<std::uint32_t> leader(emitters.size());
    for (std::size_t i = 0; i < emitters.size(); ++i) {
        leader[i] = c.find(static_cast<std::uint32_t>(i));
    }
    return leader;
}

}  // namespace

LightTree::LightTree(std::span<const Emitter> emitters, std::span<const double> power) {
    m_lamp_of.assign(emitters.size(), k_no_lamp);
    m_member_of.assign(emitters.size(), 0);
    const std::vector<std::uint32_t> leader = lamp_leaders(emitters, power);
    // Lamps in the order of their first emitter; members in emitter order.
    std::vector<std::uint32_t> lamp_of_leader(emitters.size(), k_no_lamp);
    std::vector<std::vector<std::uint32_t>> members;
    for (std::size_t i = 0; i < emitters.size(); ++i) {
        if (!(power[i] > 0.0)) continue;
        std::uint32_t& lamp = lamp_of_leader[leader[i]];
        if (lamp == k_no_lamp) {
            lamp = static_cast<std::uint32_t>(members.size());
            members.emplace_back();
        }
        members[lamp].push_back(static_cast<std::uint32_t>(i));
        m_lamp_of[i] = lamp;
    }
    if (members.empty()) return;
    std::vector<LightBounds> lamp_bounds(members.size());
    m_lamps.resize(members.size());
    for (std::size_t l = 0; l < members.size(); ++l) {
        double total = 0.0;
        for (const std::uint32_t e : members[l]) {
            total += power[e];
            lamp_bounds[l] = merge(lamp_bounds[l], emitter_bounds(emitters[e], power[e]));
        }
        m_lamps[l].first = static_cast<std::uint32_t>(m_members.size());
        m_lamps[l].count = static_cast<std::uint32_t>(members[l].size());
        double running = 0.0;
        for (const std::uint32_t e : members[l]) {
            running += power[e];
            m_member_of[e] = static_cast<std::uint32_t>(m_members.size());
            m_members.push_back(e);
            m_member_cdf.push_back(static_cast<float>(running / total));
            m_member_pdf.push_back(static_cast<float>(power[e] / total));
        }
        m_member_cdf.back() = 1.0f;
    }
    std::vector<std::uint32_t> order(members.size());
    for (std::size_t l = 0; l < order.size(); ++l) order[l] = static_cast<std::uint32_t>(l);
    std::vector<LightBounds> bounds;
    bounds.reserve(2 * order.size() - 1);
    m_nodes.reserve(2 * order.size() - 1);
    build(order, lamp_bounds, bounds, 0, 0);
    for (std::size_t i = 0; i < m_nodes.size(); ++i) m_nodes[i].cone = LightCone(bounds[i]);
}

std::uint32_t LightTree::build(std::span<std::uint32_t> order, std::span<const LightBounds> lamps,
                               std::vector<LightBounds>& bounds, std::uint64_t trail, int depth) {
    const auto node = static_cast<std::uint32_t>(m_nodes.size());
    m_nodes.emplace_back();
    bounds.emplace_back();
    if (order.size() == 1) {
        const std::uint32_t l = order[0];
        bounds[node] = lamps[l];
        m_nodes[node].index = l;
        m_nodes[node].leaf = true;
        m_lamps[l].trail = trail;
        m_lamps[l].depth = depth;
        return node;
    }
    // Split at the median centroid along the widest axis of the centroids; ties by index, so
    // the tree depends on the scene alone. Depth stays within log2 of the lamp count.
    constexpr float k_inf = std::numeric_limits<float>::infinity();
    Point3 lo = Point3::Constant(k_inf), hi = Point3::Constant(-k_inf);
    for (const std::uint32_t l : order) {
        const Point3 c = 0.5f * (lamps[l].lo + lamps[l].hi);
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const std::size_t half = order.size() / 2;
    std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(half), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) {
                         const float ca = lamps[a].lo[axis] + lamps[a].hi[axis];
                         const float cb = lamps[b].lo[axis] + lamps[b].hi[axis];
                         return ca < cb || (ca == cb && a < b);
                     });
    build(order.first(half), lamps, bounds, trail, depth + 1);
    const std::uint32_t second =
        build(order.subspan(half), lamps, bounds, trail | (std::uint64_t{1} << depth), depth + 1);
    m_nodes[node].index = second;
    bounds[node] = merge(bounds[node + 1], bounds[second]);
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
    if (!(probability > 0.0f)) return std::nullopt;
    // Within the lamp by power, u stretched again as the power table stretches it.
    const Lamp& lamp = m_lamps[m_nodes[node].index];
    const CdfPick pick =
        pick_in_cdf(std::span<const float>(m_member_cdf).subspan(lamp.first, lamp.count),
                    std::span<const float>(m_member_pdf).subspan(lamp.first, lamp.count), u);
    const std::size_t member = lamp.first + pick.index;
    return LightChoice{m_members[member], probability * m_member_pdf[member], pick.u};
}

float LightTree::probability(const Point3& p, const Vec3& n, std::uint32_t emitter) const {
    if (emitter >= m_lamp_of.size() || m_lamp_of[emitter] == k_no_lamp) return 0.0f;
    const Lamp& lamp = m_lamps[m_lamp_of[emitter]];
    std::uint32_t node = 0;
    float probability = 1.0f;
    for (int d = 0; d < lamp.depth; ++d) {
        const float share = first_share(node, p, n);
        if (share < 0.0f) return 0.0f;
        if ((lamp.trail >> d) & 1u) {
            probability *= 1.0f - share;
            node = m_nodes[node].index;
        } else {
            probability *= share;
            node = node + 1;
        }
    }
    return probability * m_member_pdf[m_member_of[emitter]];
}

// Compiled for AVX-512, AVX2 and the baseline, chosen at start-up as the path tracer's other
// vector loops are (whitted/diffuse_lanes.cpp): the same bits on each, with no fused multiply-add.
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void LightTree::choose_in_single_lamp(
    std::span<const float> u, std::span<std::uint32_t> emitter, std::span<float> probability,
    std::span<float> stretched) const {
    const Lamp& lamp = m_lamps[m_nodes.front().index];
    const std::span<const float> cdf =
        std::span<const float>(m_member_cdf).subspan(lamp.first, lamp.count);
    const std::span<const float> pdf =
        std::span<const float>(m_member_pdf).subspan(lamp.first, lamp.count);
    const std::span<const std::uint32_t> members =
        std::span<const std::uint32_t>(m_members).subspan(lamp.first, lamp.count);
    // pick_in_cdf counts the entries <= u for a lamp of up to k_counted_cdf_entries triangles;
    // these loops count the same way, one entry at a time over a block of values, and then select
    // each value's entry. A larger lamp takes pick_in_cdf's bisection value by value.
    if (lamp.count > k_counted_cdf_entries) {
        for (std::size_t j = 0; j < u.size(); ++j) {
            const CdfPick pick = pick_in_cdf(cdf, pdf, u[j]);
            emitter[j] = members[pick.index];
            probability[j] = pdf[pick.index];
            stretched[j] = pick.u;
        }
        return;
    }
    // Every intermediate lives in the block's own arrays, which alias nothing, so that GCC makes
    // each selection a blend rather than a branch on u.
    constexpr std::size_t k_block = 256;
    std::array<std::uint32_t, k_block> index, member;
    std::array<float, k_block> low, density;
    const auto last = static_cast<std::uint32_t>(lamp.count - 1);
    for (std::size_t b = 0; b < u.size(); b += k_block) {
        const std::size_t n = std::min(k_block, u.size() - b);
        const float* x = u.data() + b;
        for (std::size_t j = 0; j < n; ++j) index[j] = 0;
        for (const float c : cdf) {
            for (std::size_t j = 0; j < n; ++j) index[j] += c <= x[j] ? 1u : 0u;
        }
        for (std::size_t j = 0; j < n; ++j) {
            index[j] = std::min(index[j], last);
            low[j] = 0.0f;
            density[j] = pdf[0];
            member[j] = members[0];
        }
        for (std::uint32_t k = 1; k < lamp.count; ++k) {
            const float low_k = cdf[k - 1], density_k = pdf[k];
            const std::uint32_t member_k = members[k];
            for (std::size_t j = 0; j < n; ++j) {
                const bool at = index[j] == k;
                low[j] = at ? low_k : low[j];
                density[j] = at ? density_k : density[j];
                member[j] = at ? member_k : member[j];
            }
        }
        for (std::size_t j = 0; j < n; ++j) {
            emitter[b + j] = member[j];
            // choose's probability is 1 at the root times the member's: the member's exactly.
            probability[b + j] = density[j];
            stretched[b + j] = stretch_in_cdf_entry(x[j], low[j], density[j]);
        }
    }
}

}  // namespace radbake::mesh
