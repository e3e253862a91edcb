#pragma once
// Light selection that accounts for where the light arrives: a bounding-volume hierarchy over
// the emitters whose nodes bound their emitters' positions, directions of emission and power
// (Conty Estevez and Kulla 2018, "Importance Sampling of Many Lights with Adaptive Tree
// Splitting"; the bounds and importance of pbrt-v4's BVHLightSampler). Walking down from the
// root, each step picks a child in proportion to an upper estimate of what it can send to the
// shading point: power, over squared distance, times the best cosines its bounds allow at the
// emitter and at the receiver. An emitter no point of whose bounds can light the point is
// never chosen there. Choices and their probabilities depend only on their arguments.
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
    /// that receives); zero when none can arrive.
    float importance(const Point3& p, const Vec3& n) const;
};

/// The smallest cone this construction finds that holds two cones; both axes unit.
LightBounds merge(const LightBounds& a, const LightBounds& b);

/// A chosen emitter, its probability, and the selecting value stretched back to [0, 1) within
/// the chosen emitter's share, so that a stratified value stays stratified on each emitter.
struct LightChoice {
    std::uint32_t emitter = 0;
    float probability = 0.0f;
    float u = 0.0f;
};

class LightTree {
public:
    LightTree() = default;
    /// Over `emitters` with selection weights `power` (one each); emitters of zero weight are
    /// left out and never chosen.
    LightTree(std::span<const Emitter> emitters, std::span<const double> power);

    bool empty() const { return m_nodes.empty(); }
    /// An emitter for point p of normal n, from u in [0, 1); empty when no emitter can light p.
    std::optional<LightChoice> choose(const Point3& p, const Vec3& n, float u) const;
    /// The probability that choose(p, n, .) returns `emitter`.
    float probability(const Point3& p, const Vec3& n, std::uint32_t emitter) const;
    std::size_t node_count() const { return m_nodes.size(); }

private:
    struct Node {
        LightCone cone;
        /// A leaf's emitter, or an interior node's second child (its first follows it).
        std::uint32_t index = 0;
        bool leaf = false;
    };
    std::uint32_t build(std::span<std::uint32_t> order, std::span<const LightBounds> leaves,
                        std::uint64_t trail, int depth);
    /// The probability of the first child at an interior node, from the two importances;
    /// negative when neither child can light the point.
    float first_share(std::uint32_t node, const Point3& p, const Vec3& n) const;

    std::vector<Node> m_nodes;
    std::vector<LightBounds> m_bounds;  ///< per node, while building
    /// Per emitter: the turns from the root to its leaf (bit d set: second child at depth d),
    /// and its depth; depth -1 for emitters not in the tree.
    std::vector<std::uint64_t> m_trail;
    std::vector<int> m_depth;
};

}  // namespace radbake::mesh
