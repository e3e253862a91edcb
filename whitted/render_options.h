#pragma once
// Options of the reference path tracer (whitted/path_tracer.h), filled by `radbake render`.
#include <cstdint>
#include <optional>

#include "mesh/texture.h"
#include "whitted/pixel_filter.h"

namespace radbake::whitted {

/// How the path tracer draws its random numbers.
enum class SamplerKind {
    /// Per-pixel Owen-scrambled Sobol (0,2)-sequence pairs, one pair per dimension pair, padded
    /// by hashed shuffling (Burley 2020); deep dimensions fall back to Rng.
    sobol,
    /// Independent uniform numbers from Rng keyed by (seed, pixel, sample): the baseline.
    independent,
};

inline constexpr int k_unlimited_depth = -1;

struct RenderOptions {
    int samples_per_pixel = 16;
    std::uint64_t seed = 0;
    /// Most scattering events per path: 0 shows emitters only, 1 adds direct light, and so on.
    /// k_unlimited_depth: paths end by Russian roulette only (from the third bounce, on
    /// throughput).
    int max_depth = k_unlimited_depth;
    /// Image size; 0 keeps the scene camera's.
    int width = 0;
    int height = 0;
    SamplerKind sampler = SamplerKind::sobol;
    /// How samples become pixels (whitted/film.h): box keeps each sample in its own pixel.
    PixelFilterKind pixel_filter = PixelFilterKind::box;
    /// Replaces every texture map's filter (--texture-filter). path_trace builds its geometry
    /// with it; path_trace_with_stats uses the geometry's (SceneGeometry's constructor).
    std::optional<mesh::TextureFilter> texture_filter;
    /// The path tracer draws each bounce's numbers for a whole wave at once and shades its
    /// diffuse bounces as vector lanes (docs/path-tracer.md, "Parallelism and cost"). False
    /// draws and shades one path at a time: the same image bytes, slower. For the tests that
    /// check that, and for measurements; `radbake render` always batches.
    bool batch_waves = true;
};

}  // namespace radbake::whitted
