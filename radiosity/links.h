#pragma once
// Links of hierarchical radiosity: the light exchanged between two nodes of the hierarchy,
// estimated with Embree shadow rays between stratified points of the two nodes.
#include <cstdint>
#include <vector>

#include "mesh/math.h"
#include "radiosity/hierarchy.h"
#include "radiosity/ray_scene.h"

namespace radbake::radiosity {

/// One interaction, used in both directions: side `side_a` of node a gathers f_ab B_b(side_b)
/// of irradiance and side `side_b` of b gathers f_ba B_a(side_a), with reciprocity
/// side_area(a) f_ab = side_area(b) f_ba. f_ab is the form factor from a to b averaged over a
/// (Cohen & Wallace eq. 2.7): (1 / A_a) integral over a and b of cos cos / (pi r^2) V.
struct Link {
    std::uint32_t a = k_no_node, b = k_no_node;
    float f_ab = 0;
    /// Spread (largest minus smallest) of the point-to-node coefficient over the samples on a
    /// (of b at points of a) and on b: how far the link is from a constant exchange. The
    /// refinement oracle weighs them with the source's radiosity (docs/radiosity.md).
    float spread_a = 0, spread_b = 0;
    std::uint8_t side_a = k_front, side_b = k_front;
    /// f_ab comes from a second, independent set of samples (see LinkEstimator::evaluate).
    bool estimated = false;
};

/// Link estimator over a frozen ray scene (everything that occludes: the input faces, mirrors
/// and glass). Thread-safe: evaluate() reads the hierarchy and the ray scene only.
class LinkEstimator {
public:
    LinkEstimator(const Hierarchy& hierarchy, const RayScene& rays, std::uint64_t seed)
        : m_h(hierarchy), m_rays(rays), m_seed(seed) {}

    /// Estimates the link between distinct nodes a and b with `samples` point pairs (stratified
    /// on both nodes, paired by a random permutation; one shadow ray each). When one node is an
    /// element, the coefficient at the other node's points is the exact point-to-triangle form
    /// factor (Lambert's contour integral) times the shadow ray's visibility. The draws depend
    /// only on (seed, a, b). One link per pair of sides that saw each other (none when no
    /// sample did and the spreads are 0). `shadow_rays` is incremented by the rays cast.
    /// `pass` selects an independent set of samples: the refinement oracle decides on the
    /// spreads of pass 0, and the coefficient of a link that is kept is estimated again with
    /// pass 1, so that keeping a link never depends on the samples of its own estimate (that
    /// selection measured a pair of perpendicular squares 13% dark at --error 1).
    std::vector<Link> evaluate(std::uint32_t a, std::uint32_t b, int samples,
                               std::uint64_t& shadow_rays, int pass = 0) const;

private:
    const Hierarchy& m_h;
    const RayScene& m_rays;
    std::uint64_t m_seed;
};

}  // namespace radbake::radiosity
