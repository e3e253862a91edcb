#pragma once
// Lightmaps: the bake's radiance (or irradiance) sampled into texel atlases over the patches'
// lightmap UVs (mesh/uv_atlas.h), as engines consume baked lighting. Files and their units:
// docs/lightmaps.md.
#include <filesystem>
#include <string_view>
#include <vector>

#include "mesh/image.h"
#include "mesh/uv_atlas.h"
#include "radiosity/bake.h"

namespace radbake::radiosity {

/// radiance: front-side exitant radiance L (W sr^-1 m^-2), what a viewer shows;
/// irradiance: incident irradiance H at the front side (W m^-2), L = rho H / pi + L_e.
enum class LightmapContent { radiance, irradiance };

struct LightmapOptions {
    mesh::AtlasOptions atlas;
    LightmapContent content = LightmapContent::radiance;
};

struct Lightmap {
    mesh::UvAtlas atlas;
    LightmapContent content = LightmapContent::radiance;
    std::vector<Image> pages;  ///< atlas.pages images of page_size^2 texels, linear Rec.709
};

/// Samples the bake into an atlas of its patches. A texel takes the value at the point of its
/// chart nearest its centre among the triangles its square overlaps (its centre when inside),
/// interpolated from the bake's front-side shading vertices: so it never reads a surface it
/// does not overlap, and texels on both sides of a chart seam read the same edge points. The
/// rest of each chart's rectangle (its gutter) is dilated from the nearest written texels.
/// Throws InputError on bad atlas options (mesh::make_uv_atlas).
Lightmap make_lightmap(const Bake& bake, const LightmapOptions& options);

/// Bilinear lookup at texel coordinates (texel centres at i + 0.5), clamped at the page's edges.
Rgb sample_bilinear(const Image& page, const Vec2& texel);

/// Front-side radiance of `patch` at barycentrics (b1, b2) read from the lightmap bilinearly (as
/// an engine would); irradiance lightmaps are turned into radiance with the patch's reflectance
/// and emission.
Rgb lightmap_radiance(const Lightmap& lightmap, const mesh::PatchMesh& patches, std::size_t patch,
                      float b1, float b2);

/// "radiance", "irradiance"; InputError on other names.
LightmapContent parse_lightmap_content(std::string_view name);
std::string_view lightmap_content_name(LightmapContent content);

/// Writes DIR/lightmap-N.exr (half-float RGB) and DIR/lightmap-N.png (sRGB preview, exposure 0)
/// per page, DIR/lightmap.json (atlas parameters, units, fill rate), baked.glb again with the
/// lightmap (write_gltf) and the "lightmap" entry of DIR/bake.json; every file atomically.
void write_lightmap(const Lightmap& lightmap, const Bake& bake, const std::filesystem::path& dir);

/// Reads the lightmap of the bake in `dir` (written by write_lightmap for `bake`): the atlas is
/// made again from the bake's patches at the recorded texel size, the pages from the EXR files.
/// Throws InputError naming the file when it is missing or does not fit the bake.
Lightmap read_lightmap(const Bake& bake, const std::filesystem::path& dir);

}  // namespace radbake::radiosity
