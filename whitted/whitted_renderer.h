#pragma once
// The Whitted renderer on a radiosity bake: camera rays that meet a diffuse patch read the baked
// radiance there; mirrors reflect and glass reflects and refracts (Whitted 1980) until the ray
// reaches a diffuse surface or max_depth. Optional render-time direct light and final gather.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "mesh/image.h"
#include "mesh/progress.h"
#include "mesh/scene.h"
#include "radiosity/bake.h"
#include "radiosity/lightmap.h"
#include "whitted/pixel_filter.h"

namespace radbake::whitted {

enum class BakeShading {
    smooth,  ///< barycentric interpolation of the bake's vertex radiance over the patch
    flat,    ///< the patch's own radiosity / pi
};

enum class GiMode {
    baked,         ///< diffuse radiance entirely from the bake
    direct_baked,  ///< direct light at render time (shadow rays) + the bake's indirect part
    gather,        ///< direct light + one diffuse bounce at render time reading the bake there
    /// diffuse radiance read bilinearly from the bake's lightmap (front sides; back sides, which
    /// lightmaps do not hold, read the bake as `baked` does)
    lightmap,
};

enum class FresnelMode { exact, schlick };

struct WhittedOptions {
    int samples_per_pixel = 16;  ///< sub-pixel samples (the path tracer's Sobol' pixel sampler)
    std::uint64_t seed = 0;
    int max_depth = 10;         ///< most specular bounces (mirror reflections, glass events)
    int width = 0, height = 0;  ///< image size; 0 keeps the scene camera's
    BakeShading shading = BakeShading::smooth;
    GiMode gi = GiMode::baked;
    FresnelMode fresnel = FresnelMode::exact;
    /// direct_baked and gather: shadow rays per diffuse hit per pixel sample.
    int light_samples = 2;
    /// gather: diffuse bounce rays per first diffuse hit per pixel sample.
    int gather_samples = 4;
    /// How samples become pixels (whitted/film.h): box keeps each sample in its own pixel.
    PixelFilterKind pixel_filter = PixelFilterKind::box;
    /// Replaces every texture map's filter (--texture-filter).
    std::optional<mesh::TextureFilter> texture_filter;
    /// GiMode::lightmap: the lightmap of the bake being rendered (radiosity::read_lightmap);
    /// required there, unused otherwise; must outlive the render.
    const radiosity::Lightmap* lightmap = nullptr;
};

struct WhittedStats {
    std::uint64_t camera_rays = 0;
    std::uint64_t rays = 0;  ///< closest-hit queries (camera rays included)
    std::uint64_t shadow_rays = 0;
    double seconds = 0.0;  ///< wall time of the render (geometry build excluded)
};

struct WhittedResult {
    Image image;
    WhittedStats stats;
};

/// Throws InputError "bake <bake_name> was made for another scene" when the bake's scene hash
/// differs from scene.content_hash(), or its patches do not fit the scene (patch count differs
/// from its radiosity arrays, or a patch names a material or object the scene lacks).
void check_bake_matches(const mesh::Scene& scene, const radiosity::Bake& bake,
                        std::string_view bake_name);

/// Ray geometry built once over the bake's patches (one mesh, prim id = patch id) and the
/// scene's mirror and dielectric triangles and spheres. Scene and bake must outlive it.
class WhittedRenderer {
public:
    /// Checks the bake against the scene (check_bake_matches with the name "bake").
    WhittedRenderer(const mesh::Scene& scene, const radiosity::Bake& bake);
    ~WhittedRenderer();
    WhittedRenderer(WhittedRenderer&&) noexcept;
    WhittedRenderer& operator=(WhittedRenderer&&) noexcept;

    /// Renders radiance through the scene camera (pinhole, thin lens or orthographic); pixels
    /// are the pixel filter's weighted means of the samples (box: plain means).
    /// Parallel over 16x16 tiles; the same bytes for any thread count. Reports ("whitted",
    /// pixel samples done, total). Throws InputError on bad options.
    Image render(const WhittedOptions& options, const ProgressFn& progress = {}) const;
    /// As render, with ray counts and wall time.
    WhittedResult render_with_stats(const WhittedOptions& options,
                                    const ProgressFn& progress = {}) const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// One-shot: builds a WhittedRenderer and renders.
Image render_whitted(const mesh::Scene& scene, const radiosity::Bake& bake,
                     const WhittedOptions& options, const ProgressFn& progress = {});

}  // namespace radbake::whitted
