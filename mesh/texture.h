#pragma once
// Textures: an image file read once, its mip pyramid, and the four lookups of docs/textures.md.
// Texture coordinates (u, v) follow the OBJ convention: u = 0 at the image's left column, v = 0
// at its bottom row; one unit of u or v spans the whole image. Texel (x, y) (row 0 at the top)
// covers u in [x, x+1) / width and v in [height - y - 1, height - y) / height; texel centres sit
// at half-integers, as in pbrt-v4 and OpenGL.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/image.h"
#include "mesh/math.h"

namespace radbake::mesh {

enum class TextureFilter {
    nearest,      ///< the base-level texel under (u, v)
    bilinear,     ///< the four nearest base-level texels, bilinearly weighted
    trilinear,    ///< bilinear on the two mip levels around the footprint's larger extent
    anisotropic,  ///< up to k_max_anisotropy trilinear taps along the footprint's major axis
};
enum class TextureWrap { repeat, clamp };

/// Longest ratio of major to minor footprint axis the anisotropic filter follows (pbrt-v4's
/// default maxAnisotropy); beyond it the minor axis is widened, which blurs rather than aliases.
inline constexpr int k_max_anisotropy = 16;

/// "nearest", "bilinear", "trilinear", "anisotropic"; empty for anything else.
std::optional<TextureFilter> parse_texture_filter(std::string_view name);
std::optional<TextureWrap> parse_texture_wrap(std::string_view name);
const char* texture_filter_name(TextureFilter filter);

/// How far a pixel's footprint reaches in texture space: the change of (u, v) from one pixel to
/// the next along x and along y (zero when unknown, which makes every filter sample the base
/// level).
struct UvFootprint {
    Vec2 uv = Vec2::Zero();
    Vec2 duv_dx = Vec2::Zero();
    Vec2 duv_dy = Vec2::Zero();
};

/// An image (linear RGB) and its mip pyramid, built once. Level 0 is the image; level l + 1 has
/// max(1, floor(size_l / 2)) texels along each axis, each the exact area average of the part of
/// level l it covers (destination texel i spans [i, i+1) * size_l / size_{l+1} source texels, so
/// an odd size mixes fractional texels). Every level's mean therefore equals the base mean: exactly
/// (up to float rounding of the stored texels) for any size, and a 2x2 box for power-of-two sizes.
class Texture {
public:
    /// Throws std::invalid_argument on an empty image.
    explicit Texture(Image base);

    int levels() const { return static_cast<int>(m_levels.size()); }
    const Image& level(int l) const { return m_levels[static_cast<std::size_t>(l)]; }
    int width() const { return m_levels[0].width; }
    int height() const { return m_levels[0].height; }
    /// Mean of the base level (computed in double).
    Rgb mean() const { return m_mean; }
    /// Largest and smallest value of each channel over the base level.
    Rgb max() const { return m_max; }
    Rgb min() const { return m_min; }
    /// FNV-1a of the base level's size and texels: scenes hash it so that a changed texture file
    /// invalidates a bake.
    std::uint64_t content_hash() const { return m_hash; }

    Rgb texel(int l, int x, int y, TextureWrap wrap) const;
    Rgb nearest(const Vec2& uv, TextureWrap wrap) const;
    /// Bilinear on level l (an integer in [0, levels())).
    Rgb bilinear(const Vec2& uv, int l, TextureWrap wrap) const;
    /// Bilinear on the levels around log2(width_texels), width_texels measured in base texels,
    /// blended linearly; below one texel it is bilinear on level 0.
    Rgb trilinear(const Vec2& uv, float width_texels, TextureWrap wrap) const;
    /// N = ceil(major / minor) trilinear taps (N <= k_max_anisotropy) spread evenly along the
    /// major axis of the footprint parallelogram, each with the minor axis's width.
    Rgb anisotropic(const UvFootprint& footprint, TextureWrap wrap) const;
    Rgb lookup(const UvFootprint& footprint, TextureFilter filter, TextureWrap wrap) const;

    /// Area-weighted mean of the bilinearly reconstructed texture over the triangle with corner
    /// coordinates `uv`: midpoint rule on a regular subdivision of the triangle, on the mip level
    /// where the triangle spans at most a few hundred texels, with at most max_samples points.
    /// Exact for a constant texture; converges as O(h^2) in the sub-triangle size otherwise.
    Rgb triangle_mean(const std::array<Vec2, 3>& uv, TextureWrap wrap,
                      int max_samples = 1024) const;

private:
    std::vector<Image> m_levels;
    Rgb m_mean = Rgb::Zero();
    Rgb m_max = Rgb::Zero(), m_min = Rgb::Zero();
    std::uint64_t m_hash = 0;
};

/// Textures of one scene, each file read and its pyramid built once however many materials
/// name it.
class TextureCache {
public:
    /// The texture of `file`, read on first use (read_texture_image). Throws InputError naming
    /// the file when it is missing or unreadable.
    std::shared_ptr<const Texture> get(const std::filesystem::path& file);
    /// The texture of an encoded PNG or JPEG held in memory (an image embedded in a glTF
    /// model), decoded on first use; `name` keys the cache and names it in messages
    /// ("room.glb: images[2]").
    std::shared_ptr<const Texture> get_encoded(const std::string& name,
                                               std::span<const unsigned char> bytes);

private:
    std::shared_ptr<const Texture> add(const std::string& key, Image image,
                                       const std::string& name);

    std::map<std::string, std::shared_ptr<const Texture>> m_textures;
};

/// Reads a texture: PNG or JPEG through stb (8-bit sRGB, decoded to linear), EXR as stored
/// (linear). Throws InputError naming the file on a missing or unreadable file.
Image read_texture_image(const std::filesystem::path& path);
/// Decodes an encoded 8-bit PNG or JPEG from memory through stb (sRGB decoded to linear).
/// Throws InputError naming `name` when the bytes are no such image.
Image decode_texture_image(std::span<const unsigned char> bytes, const std::string& name);

/// A material's use of a texture: value(u, v) = scale * lookup.
struct TextureMap {
    std::shared_ptr<const Texture> texture;  ///< shared by every material naming the same file
    std::filesystem::path file;              ///< as resolved, for messages
    TextureFilter filter = TextureFilter::bilinear;
    TextureWrap wrap = TextureWrap::repeat;
    Rgb scale = Rgb::Ones();

    explicit operator bool() const { return texture != nullptr; }
    /// `filter_override`, when given, replaces the map's own filter (--texture-filter).
    Rgb value(const UvFootprint& footprint,
              std::optional<TextureFilter> filter_override = std::nullopt) const {
        return scale * texture->lookup(footprint, filter_override.value_or(filter), wrap);
    }
    /// scale * the area-weighted mean over a triangle of texture coordinates.
    Rgb triangle_mean(const std::array<Vec2, 3>& uv, int max_samples = 1024) const {
        return scale * texture->triangle_mean(uv, wrap, max_samples);
    }
};

/// Barycentric weights (b1, b2) of `q` projected on the plane of triangle (a, b, c), so that
/// q ~ (1 - b1 - b2) a + b1 b + b2 c (least squares in double; zero for a degenerate triangle).
Vec2 plane_barycentric(const Point3& q, const Point3& a, const Point3& b, const Point3& c);

/// Latitude-longitude coordinates of a unit direction d from a sphere's centre (y up):
/// u = 0.5 + atan2(d.x, -d.z) / (2 pi) (u = 0.5 toward -z, 0.75 toward +x, the seam u = 0 toward
/// +z), v = 1 - acos(d.y) / pi (v = 1 at the north pole +y, the image's top row).
Vec2 sphere_uv(const Vec3& d);

}  // namespace radbake::mesh
