#pragma once
// Light selection that accounts for where the light arrives: a bounding-volume hierarchy over
// the emitters whose nodes bound their emitters' positions, directions of emission and power
// (Conty Estevez and Kulla 2018, "Importance Sampling of Many Lights with Adaptive Tree
// Splitting"; the bounds and importance of pbrt-v4's BVHLightSampler). Walking down from the
// root, each step picks a child in proportion to an upper estimate of what it can send to the
// shading point: power, over squared distance, times the best cosines its bounds allow at the
// emitter and at the receiver. An emitter no point of whose bounds can light the point is
// never chosen there. Choices and their probabilities depend only on their arguments.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "mesh/math.h"

namespace radbake::mesh {

struct Emitter;

/// What a node knows of its emitters: a box around them, their total power, and a cone of
/// directions around `axis` that holds every emitting normal (half-angle theta_o) widened by
/// theta_e, the angle beyond a normal at which an emitter still emits (pi/2 for diffuse).
struct LightBounds {
    Point3 lo = Point3::Zero(), hi = Point3::Zero();
    double power = 0.0;
    Vec3 axis = Vec3::UnitZ();
    float cos_theta_o = 1.0f;  ///< -1: normals in every direction (spheres)
    float cos_theta_e = 0.0f;
};

/// LightBounds in the form the importance is computed from, once per node: the box's bounding
/// sphere and the cone's sine.
struct LightCone {
    LightCone() = default;
    explicit LightCone(const LightBounds& b);

    Point3 centre = Point3::Zero();
    float radius = 0.0f, radius2 = 0.0f;
    Vec3 axis = Vec3::UnitZ();
    float cos_theta_o = 1.0f, sin_theta_o = 0.0f, cos_theta_e = 0.0f;
    float power = 0.0f;

    /// An upper estimate of the light these bounds send to point p of unit normal n (the side
    /// that receives); zero when none can arrive. Inline and without branches on the angles:
    /// every light sample evaluates it twice per level of the tree.
    float importance(const Point3& p, const Vec3& n) const {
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
        const float cos_w = axis.dot(w);
        const float sin_w = std::sqrt(std::max(0.0f, 1.0f - cos_w * cos_w));
        const float cos_x = cos_w * cos_theta_o + sin_w * sin_theta_o;  // theta_x = w - o
        const float sin_x = sin_w * cos_theta_o - cos_w * sin_theta_o;
        const bool within = cos_w >= cos_theta_o || cos_x >= cos_b;  // theta_x <= theta_b
        const float cos_emit = within ? 1.0f : cos_x * cos_b + sin_x * sin_b;
        // At the receiver: the smallest angle between n and a direction into the sphere.
        const float cos_i = -w.dot(n);
        const float sin_i = std::sqrt(std::max(0.0f, 1.0f - cos_i * cos_i));
        const float cos_receive = cos_i >= cos_b ? 1.0f : cos_i * cos_b + sin_i * sin_b;
        const float value = power * cos_emit * cos_receive * (inv_d * inv_d);
        return cos_emit > cos_theta_e && cos_receive > 0.0f ? value : 0.0f;
    }
};

/// A chosen emitter, its probability, and the selecting value stretched back to [0, 1) within
/// the chosen emitter's share, so that a stratified value stays stratified on each emitter.
struct LightChoice {
    std::uint32_t emitter = 0;
    float probability = 0.0f;
    float u = 0.0f;
};

/// The tree's leaves are lamps: connected pieces of emitting triangles (sharing corner
/// positions), or one sphere each. A lamp's triangles are chosen by their power, as a renderer
/// picks a point on one mesh light; the tree chooses between lamps. So one lamp made of many
/// triangles costs no more than a single emitter, and a scene with one lamp pays nothing.
class LightTree {
public:
    LightTree() = default;
    /// Over `emitters` with selection weights `power` (one each); emitters of zero weight are
    /// left out and never chosen.
    LightTree(std::span<const Emitter> emitters, std::span<const double> power);

    bool empty() const { return m_lamps.empty(); }
    std::size_t lamp_count() const { return m_lamps.size(); }
    /// An emitter for point p of unit normal n (the side that receives), from u in [0, 1);
    /// empty when no lamp can light p.
    std::optional<LightChoice> choose(const Point3& p, const Vec3& n, float u) const;
    /// The probability that choose(p, n, .) returns `emitter`.
    float probability(const Point3& p, const Vec3& n, std::uint32_t emitter) const;
    /// Whether choose() goes by u alone: one lamp, so there are no bounds to weigh.
    bool single_lamp() const { return m_nodes.size() == 1; }
    /// choose(., ., u[i]) for every i, when single_lamp(): the same emitters, probabilities and
    /// stretched values, bit for bit, by loops that the compiler vectorises (for a lamp of few
    /// triangles), for callers that choose for many points at once. The spans are as long as u.
    void choose_in_single_lamp(std::span<const float> u, std::span<std::uint32_t> emitter,
                               std::span<float> probability, std::span<float> stretched) const;

private:
    struct Node {
        LightCone cone;
        /// A leaf's lamp, or an interior node's second child (its first follows it).
        std::uint32_t index = 0;
        bool leaf = false;
    };
    struct Lamp {
        std::uint32_t first = 0, count = 0;  ///< its emitters in m_members
        /// The turns from the root to its leaf (bit d set: second child at depth d).
        std::uint64_t trail = 0;
        int depth = 0;
    };
    std::uint32_t build(std::span<std::uint32_t> order, std::span<const LightBounds> lamps,
                        std::vector<LightBounds>& bounds, std::uint64_t trail, int depth);
    /// The probability of the first child at an interior node, from the two importances;
    /// negative when neither child can light the point.
    float first_share(std::uint32_t node, const Point3& p, const Vec3& n) const;

    std::vector<Node> m_nodes;
    std::vector<Lamp> m_lamps;
    std::vector<std::uint32_t> m_members;  ///< emitters, lamp by lamp
    /// Per member: inclusive CDF within its lamp (last entry 1), and probability within it.
    std::vector<float> m_member_cdf, m_member_pdf;
    /// Per emitter: its lamp (k_no_lamp when left out) and its place in m_members.
    static constexpr std::uint32_t k_no_lamp = 0xffffffffu;
    std::vector<std::uint32_t> m_lamp_of, m_member_of;
};

}  // namespace radbake::mesh
