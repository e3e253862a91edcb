#pragma once
// Final gather at the shading vertices of a solved bake: each vertex's radiance is measured
// where it is, from the emitters (light sampling with shadow rays) and from the solved surfaces
// (cosine rays that read the bake's interpolated radiance where they land), instead of the
// area-weighted mean of the patches around it. The hierarchical method uses it: its leaves'
// radiosity carries the noise of few links each, and a patch's mean says little about the
// corner or the shadow edge its vertex sits on. docs/radiosity.md gives the estimator.
#include <cstdint>

#include "mesh/patches.h"
#include "mesh/progress.h"
#include "mesh/scene.h"
#include "radiosity/vertex_radiance.h"

namespace radbake::radiosity {

inline constexpr int k_default_gather_rays = 1024;
/// 256: on the multi-room floor, where most of a vertex's samples land on lamps of other rooms,
/// 64 left the picture's relMSE at 2.85e-4 and 256 took it to 1.45e-4 (docs/radiosity.md).
inline constexpr int k_default_gather_light_samples = 256;

struct FinalGatherOptions {
    int rays = k_default_gather_rays;                    ///< cosine rays per vertex side
    int light_samples = k_default_gather_light_samples;  ///< shadow rays per vertex side
    std::uint64_t seed = 1;
};

struct FinalGatherStats {
    std::size_t vertex_sides = 0;  ///< shading vertex sides gathered (T-vertices are not)
    /// Of those, the sides on a contact line under a near occluder, gathered again a few of
    /// its gaps away from it (the band it darkens is narrower than the leaves).
    std::size_t offset_sides = 0;
    std::uint64_t gather_rays = 0, shadow_rays = 0;
    double seconds = 0;
};

/// Replaces the radiance of every shading vertex of `vertices` (made for `patches` and averaged
/// from their solved radiosity, average_to_vertices) by a gather at the vertex:
/// L = E / pi + rho (E_direct / pi + mean L_hit). E_direct comes from the scene's emitters, or,
/// for a bare patch mesh without a scene's geometry, from the emitting patches of `emitters`.
/// L_hit is the radiance of `source` (shading vertices of `source_patches`: the averaged bake
/// itself, or an earlier gather), less emission, where each cosine ray lands; mirrors, glass and
/// misses give nothing, as in the hierarchical solve. Sides whose averaged radiance is zero stay
/// zero; T-vertices are re-anchored afterwards. The same bytes for any thread count. Progress
/// phase: "final gather".
FinalGatherStats final_gather(const mesh::Scene& scene, const mesh::PatchMesh& emitters,
                              const mesh::PatchMesh& source_patches, const VertexRadiance& source,
                              const mesh::PatchMesh& patches, VertexRadiance& vertices,
                              const FinalGatherOptions& options, const ProgressFn& progress = {});

}  // namespace radbake::radiosity
