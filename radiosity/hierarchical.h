#pragma once
// Hierarchical radiosity with clustering: links between nodes of a Hierarchy refined where their
// estimated transport error exceeds a threshold, solved by gathering over links and push-pull
// through the hierarchy (Hanrahan, Salzman and Aupperle 1991; Smits, Arvo and Greenberg 1994).
// docs/radiosity.md describes the oracle and the estimators.
#include <cstdint>
#include <optional>
#include <vector>

#include "mesh/patches.h"
#include "mesh/progress.h"
#include "mesh/scene.h"
#include "radiosity/final_gather.h"
#include "radiosity/solvers.h"
#include "radiosity/vertex_radiance.h"

namespace radbake::radiosity {

inline constexpr float k_default_link_error = 0.2f;
inline constexpr int k_default_link_samples = 16;
inline constexpr int k_default_cluster_samples = 64;

struct HierarchicalOptions {
    /// Refine a link when rho_receiver * B_source * spread exceeds error * (the scene's average
    /// radiosity over all sides); 0: k_default_link_error.
    float error = 0;
    /// Elements whose longest edge is at most this are not split, scene units; 0: the scene's
    /// bounding-box diagonal / 200.
    float min_edge = 0;
    int link_samples = 0;     ///< shadow rays of a link between elements; 0: default
    int cluster_samples = 0;  ///< shadow rays of a link with a cluster end; 0: default
    int max_rounds = 6;       ///< refine-and-solve rounds at most
    /// Refinement stops (links are kept as they are) past this many links; 0: 64 M.
    std::size_t max_links = 0;
    /// Refinement (of links and by the final gather) stops, keeping what it has, when the
    /// nodes, links and gathered vertices would take more than this many bytes; 0: no bound.
    std::uint64_t max_bytes = 0;
    std::uint64_t seed = 1;
    /// The final gather at the leaves' vertices (final_gather.h); rays 0: none, the vertex
    /// radiance is then the mean of the leaves around each vertex (the caller's).
    FinalGatherOptions gather;
    /// Passes of gather-driven refinement: leaves whose gathered corner radiance (luminance)
    /// spreads by more than gather_contrast times (their mean + the scene's average radiance)
    /// are split, down to half min_edge, and the vertices gathered again.
    int gather_passes = 4;
    float gather_contrast = 0;   ///< 0: error / 4
    float crease_angle = 30.0f;  ///< of the shading vertices the gather measures
};

/// Links counted by the kinds of their two ends.
struct LinkCounts {
    std::size_t cluster_cluster = 0, cluster_element = 0, element_element = 0;
    std::size_t total() const { return cluster_cluster + cluster_element + element_element; }
};

struct RefinementRound {
    std::size_t links = 0;     ///< after the round's refinement
    std::size_t elements = 0;  ///< element nodes after it
    std::size_t leaves = 0;
    std::uint64_t links_evaluated = 0;
    int sweeps = 0;       ///< gather / push-pull sweeps of its solve
    double residual = 0;  ///< largest channel's relative residual after its solve
    double seconds = 0;   ///< since the start of the hierarchical solve
};

struct HierarchyStats {
    std::size_t input_faces = 0;
    std::size_t elements = 0, leaves = 0;
    std::size_t clusters = 0, planar_clusters = 0, volume_clusters = 0;
    std::size_t curved_clusters = 0;  ///< of the planar clusters, those of curved groups
    LinkCounts links;
    int max_level = 0;  ///< deepest bisection below an input face
    std::vector<std::size_t> leaves_per_level;
    std::vector<RefinementRound> rounds;
    std::uint64_t link_rays = 0;    ///< shadow rays of the link estimates
    std::uint64_t escape_rays = 0;  ///< rays of the escaped-power estimate
    std::size_t link_bytes = 0, node_bytes = 0;
    double bytes_per_link = 0;
    float error = 0, min_edge = 0;  ///< as used (defaults resolved)
    int link_samples = 0, cluster_samples = 0;
    double refine_seconds = 0, solve_seconds = 0, escape_seconds = 0;
    FinalGatherStats gather;  ///< summed over the gather passes; seconds: all of them
    int gather_rays = 0, gather_light_samples = 0;  ///< per vertex side; rays 0: no gather
    float gather_contrast = 0;                      ///< as used
    int gather_passes = 0;                          ///< gathers run
    bool memory_limit_reached = false;  ///< refinement stopped at HierarchicalOptions::max_bytes
    std::size_t gather_splits = 0;      ///< leaves split by gather-driven refinement
};

struct HierarchicalSolution {
    /// The leaf elements, the bake's patches: positions are the input faces' vertices and the
    /// bisection midpoints (PatchMesh::midpoint_of), so that T-vertices can be found.
    mesh::PatchMesh patches;
    RadiositySolution solution;  ///< per leaf side (unknown 2 * leaf + side)
    /// The shading vertices with their gathered radiance (when the final gather is on).
    std::optional<VertexRadiance> vertices;
    HierarchyStats stats;
};

/// Solves B = E + rho F B on `faces` (the input faces after repair, as patches: the roots of the
/// element trees) of `scene`, whose mirror and glass surfaces occlude. `solver` gives the
/// tolerance and the sweep cap of each round's solve. The same bytes for any thread count.
/// Progress phases: "refine" and "gather". Throws InputError on bad options.
HierarchicalSolution solve_hierarchical(const mesh::Scene& scene, const mesh::PatchMesh& faces,
                                        const HierarchicalOptions& options,
                                        const SolverOptions& solver,
                                        const ProgressFn& progress = {});

}  // namespace radbake::radiosity
