#pragma once
// The reference renderer: unidirectional path tracing with next-event estimation and multiple
// importance sampling (power heuristic, Veach 1997) between light and BSDF sampling.
#include <cstdint>

#include "mesh/image.h"
#include "mesh/progress.h"
#include "mesh/scene.h"
#include "whitted/render_options.h"
#include "whitted/scene_geometry.h"

namespace radbake::whitted {

struct PathTraceStats {
    std::uint64_t samples = 0;       ///< camera paths
    std::uint64_t closest_rays = 0;  ///< closest-hit queries, camera rays included
    std::uint64_t shadow_rays = 0;   ///< occlusion queries
    double seconds = 0.0;            ///< wall-clock time of the render (geometry build excluded)
};

struct PathTraceResult {
    Image image;
    PathTraceStats stats;
};

/// Renders radiance through the scene camera (size overridden by options.width/height), each
/// pixel the options.pixel_filter-weighted mean of the paths splatted on it (box: the mean of
/// its own options.samples_per_pixel paths). Parallel over 16x16 tiles;
/// the result is the same bytes for any thread count. Reports ("path tracing", samples done,
/// total samples). Throws InputError on bad options (spp < 1, negative size or depth < -1).
Image path_trace(const mesh::Scene& scene, const RenderOptions& options,
                 const ProgressFn& progress = {});

/// As path_trace on prebuilt geometry (benchmarks, repeated renders), with counters.
PathTraceResult path_trace_with_stats(const SceneGeometry& geometry, const RenderOptions& options,
                                      const ProgressFn& progress = {});

}  // namespace radbake::whitted
