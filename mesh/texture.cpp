#include "mesh/texture.h"

#include <stb_image.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "mesh/errors.h"
#include "mesh/fnv1a.h"
#include "mesh/image.h"
#include "mesh/line_reader.h"
#include "mesh/model_reader.h"

namespace radbake::mesh {
namespace {

Image decode_8bit(const unsigned char* rgb, int width, int height) {
    // A table: 256 values, each decoded once.
    float table[256];
    for (int i = 0; i < 256; ++i) table[i] = srgb_decode(static_cast<float>(i) / 255.0f);
    Image image(width, height);
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        image.pixels[i] = Rgb(table[rgb[3 * i]], table[rgb[3 * i + 1]], table[rgb[3 * i + 2]]);
    }
    return image;
}

Image read_jpeg(const std::filesystem::path& path) {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) throw InputError(path.string() + ": cannot open");
    int width = 0, height = 0, channels = 0;
    unsigned char* data = stbi_load_from_file(file, &width, &height, &channels, 3);
    std::fclose(file);
    if (!data) {
        throw InputError(path.string() + ": cannot read JPEG (" + stbi_failure_reason() + ")");
    }
    Image image = decode_8bit(data, width, height);
    stbi_image_free(data);
    return image;
}

// Weights of the exact area resampling from n source texels to m <= n destination texels:
// destination i covers [i, i+1) * n / m; each source texel contributes its overlap, / (n / m).
struct Tap {
    int source;
    double weight;
};
std::vector<std::vector<Tap>> area_weights(int n, int m) {
    std::vector<std::vector<Tap>> taps(static_cast<std::size_t>(m));
    const double ratio = static_cast<double>(n) / m;
    for (int i = 0; i < m; ++i) {
        const double lo = i * ratio, hi = (i + 1) * ratio;
        for (int s = static_cast<int>(std::floor(lo)); s < n && s < hi; ++s) {
            const double overlap = std::min(hi, s + 1.0) - std::max(lo, double(s));
            if (overlap > 0) taps[static_cast<std::size_t>(i)].push_back({s, overlap / ratio});
        }
    }
    return taps;
}

Image downsample(const Image& src) {
    const int w = std::max(1, src.width / 2), h = std::max(1, src.height / 2);
    const auto wx = area_weights(src.width, w), wy = area_weights(src.height, h);
    Image dst(w, h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            Eigen::Array3d sum = Eigen::Array3d::Zero();
            for (const Tap& ty : wy[static_cast<std::size_t>(y)]) {
                for (const Tap& tx : wx[static_cast<std::size_t>(x)]) {
                    sum += (ty.weight * tx.weight) * src.at(tx.source, ty.source).cast<double>();
                }
            }
            dst.at(x, y) = sum.cast<float>();
        }
    }
    return dst;
}

int wrap_index(int i, int n, TextureWrap wrap) {
    if (wrap == TextureWrap::clamp) return std::clamp(i, 0, n - 1);
    const int r = i % n;
    return r < 0 ? r + n : r;
}

// Base texels per unit of u and v, and a footprint axis in base texels.
Vec2 in_texels(const Vec2& duv, int width, int height) {
    return Vec2(duv.x() * static_cast<float>(width), duv.y() * static_cast<float>(height));
}

}  // namespace

std::optional<TextureFilter> parse_texture_filter(std::string_view name) {
    if (name == "nearest") return TextureFilter::nearest;
    if (name == "bilinear") return TextureFilter::bilinear;
    if (name == "trilinear") return TextureFilter::trilinear;
    if (name == "anisotropic") return TextureFilter::anisotropic;
    return std::nullopt;
}

std::optional<TextureWrap> parse_texture_wrap(std::string_view name) {
    if (name == "repeat") return TextureWrap::repeat;
    if (name == "clamp") return TextureWrap::clamp;
    return std::nullopt;
}

const char* texture_filter_name(TextureFilter filter) {
    switch (filter) {
        case TextureFilter::nearest:
            return "nearest";
        case TextureFilter::bilinear:
            return "bilinear";
        case TextureFilter::trilinear:
            return "trilinear";
        case TextureFilter::anisotropic:
            return "anisotropic";
    }
    return "?";
}

Texture::Texture(Image base) {
    if (base.width <= 0 || base.height <= 0 ||
        base.pixels.size() != static_cast<std::size_t>(base.width) * base.height) {
        throw std::invalid_argument("Texture: empty or inconsistent image");
    }
    Fnv1a64 hash;
    hash.bytes(&base.width, sizeof base.width);
    hash.bytes(&base.height, sizeof base.height);
    hash.bytes(base.pixels.data(), base.pixels.size() * sizeof(Rgb));
    m_hash = hash.value;
    Eigen::Array3d sum = Eigen::Array3d::Zero();
    m_max = m_min = base.pixels[0];
    for (const Rgb& p : base.pixels) {
        sum += p.cast<double>();
        m_max = m_max.max(p);
        m_min = m_min.min(p);
    }
    m_mean = (sum / static_cast<double>(base.pixels.size())).cast<float>();
    m_levels.push_back(std::move(base));
    while (m_levels.back().width > 1 || m_levels.back().height > 1) {
        m_levels.push_back(downsample(m_levels.back()));
    }
}

Rgb Texture::texel(int l, int x, int y, TextureWrap wrap) const {
    const Image& image = level(l);
    return image.at(wrap_index(x, image.width, wrap), wrap_index(y, image.height, wrap));
}

Rgb Texture::nearest(const Vec2& uv, TextureWrap wrap) const {
    const Image& image = m_levels[0];
    const float s = uv.x() * static_cast<float>(image.width);
    const float t = (1.0f - uv.y()) * static_cast<float>(image.height);
    return texel(0, static_cast<int>(std::floor(s)), static_cast<int>(std::floor(t)), wrap);
}

Rgb Texture::bilinear(const Vec2& uv, int l, TextureWrap wrap) const {
    const Image& image = level(l);
    const float s = uv.x() * static_cast<float>(image.width) - 0.5f;
    const float t = (1.0f - uv.y()) * static_cast<float>(image.height) - 0.5f;
    const float fs = std::floor(s), ft = std::floor(t);
    const int x = static_cast<int>(fs), y = static_cast<int>(ft);
    const float ax = s - fs, ay = t - ft;
    return (1 - ax) * (1 - ay) * texel(l, x, y, wrap) + ax * (1 - ay) * texel(l, x + 1, y, wrap) +
           (1 - ax) * ay * texel(l, x, y + 1, wrap) + ax * ay * texel(l, x + 1, y + 1, wrap);
}

Rgb Texture::trilinear(const Vec2& uv, float width_texels, TextureWrap wrap) const {
    const float top = static_cast<float>(levels() - 1);
    const float lod = width_texels > 1.0f ? std::min(std::log2(width_texels), top) : 0.0f;
    if (!(lod > 0.0f)) return bilinear(uv, 0, wrap);
    const int l0 = static_cast<int>(std::floor(lod));
    const float a = lod - static_cast<float>(l0);
    if (l0 >= levels() - 1) return bilinear(uv, levels() - 1, wrap);
    return (1 - a) * bilinear(uv, l0, wrap) + a * bilinear(uv, l0 + 1, wrap);
}

Rgb Texture::anisotropic(const UvFootprint& f, TextureWrap wrap) const {
    Vec2 major = in_texels(f.duv_dx, width(), height());
    Vec2 minor = in_texels(f.duv_dy, width(), height());
    if (minor.squaredNorm() > major.squaredNorm()) std::swap(major, minor);
    const float major_length = major.norm();
    if (!(major_length > 0.0f)) return bilinear(f.uv, 0, wrap);
    const float minor_length =
        std::max(minor.norm(), major_length / static_cast<float>(k_max_anisotropy));
    const int taps =
        std::clamp(static_cast<int>(std::ceil(major_length / minor_length)), 1, k_max_anisotropy);
    const Vec2 step_uv(major.x() / static_cast<float>(width()),
                       major.y() / static_cast<float>(height()));
    Rgb sum = Rgb::Zero();
    for (int k = 0; k < taps; ++k) {
        // Tap centres at (k + 0.5) / taps - 0.5 of the major axis: evenly over the footprint.
        const float offset = (static_cast<float>(k) + 0.5f) / static_cast<float>(taps) - 0.5f;
        sum += trilinear(f.uv + offset * step_uv, minor_length, wrap);
    }
    return sum / static_cast<float>(taps);
}

Rgb Texture::lookup(const UvFootprint& f, TextureFilter filter, TextureWrap wrap) const {
    switch (filter) {
        case TextureFilter::nearest:
            return nearest(f.uv, wrap);
        case TextureFilter::bilinear:
            return bilinear(f.uv, 0, wrap);
        case TextureFilter::trilinear: {
            const float width_texels = std::max(in_texels(f.duv_dx, width(), height()).norm(),
                                                in_texels(f.duv_dy, width(), height()).norm());
            return trilinear(f.uv, width_texels, wrap);
        }
        case TextureFilter::anisotropic:
            return anisotropic(f, wrap);
    }
    return Rgb::Zero();
}

Rgb Texture::triangle_mean(const std::array<Vec2, 3>& uv, TextureWrap wrap, int max_samples) const {
    const Vec2 e1 = in_texels(uv[1] - uv[0], width(), height());
    const Vec2 e2 = in_texels(uv[2] - uv[0], width(), height());
    const double area_texels = 0.5 * std::fabs(double(e1.x()) * e2.y() - double(e1.y()) * e2.x());
    // Coarsest level where the triangle still covers at most 256 texels...
    int l = 0;
    double texels = area_texels;
    while (texels > 256.0 && l + 1 < levels()) {
        texels /= 4.0;
        ++l;
    }
    // ...and 4^k sub-triangles, at least 16 per texel of that level, at most max_samples.
    int k = 0;
    while (std::pow(4.0, k + 1) <= max_samples && std::pow(4.0, k) < 16.0 * texels) ++k;
    const int n = 1 << k;  // n x n grid of the triangle, n^2 sub-triangles
    Eigen::Array3d sum = Eigen::Array3d::Zero();
    const float inv = 1.0f / static_cast<float>(n);
    auto at = [&](float a, float b) {  // barycentric (a, b) on edges uv1 - uv0, uv2 - uv0
        return Vec2(uv[0] + a * (uv[1] - uv[0]) + b * (uv[2] - uv[0]));
    };
    for (int i = 0; i < n; ++i) {
        for (int j = 0; i + j < n; ++j) {
            // Upward sub-triangle (i, j), (i+1, j), (i, j+1): centroid.
            sum += bilinear(at((i + 1.0f / 3) * inv, (j + 1.0f / 3) * inv), l, wrap).cast<double>();
            // Downward one (i+1, j), (i+1, j+1), (i, j+1), present when i + j + 2 <= n.
            if (i + j + 2 <= n) {
                sum += bilinear(at((i + 2.0f / 3) * inv, (j + 2.0f / 3) * inv), l, wrap)
                           .cast<double>();
            }
        }
    }
    return (sum / static_cast<double>(n) / static_cast<double>(n)).cast<float>();
}

std::shared_ptr<const Texture> TextureCache::add(const std::string& key, Image image,
                                                 const std::string& name) {
    check_finite(image, name);
    if (image.width <= 0 || image.height <= 0) throw InputError(name + ": empty image");
    for (const Rgb& p : image.pixels) {
        if ((p < 0.0f).any()) throw InputError(name + ": negative texel value");
    }
    return m_textures.emplace(key, std::make_shared<const Texture>(std::move(image))).first->second;
}

std::shared_ptr<const Texture> TextureCache::get(const std::filesystem::path& file) {
    std::error_code ec;
    const std::filesystem::path canonical = std::filesystem::weakly_canonical(file, ec);
    const std::string key = ec ? file.lexically_normal().string() : canonical.string();
    if (const auto it = m_textures.find(key); it != m_textures.end()) return it->second;
    return add(key, read_texture_image(file), file.string());
}

std::shared_ptr<const Texture> TextureCache::get_encoded(const std::string& name,
                                                         std::span<const unsigned char> bytes) {
    const std::string key = "encoded:" + name;
    if (const auto it = m_textures.find(key); it != m_textures.end()) return it->second;
    return add(key, decode_texture_image(bytes, name), name);
}

Image decode_texture_image(std::span<const unsigned char> bytes, const std::string& name) {
    int width = 0, height = 0, channels = 0;
    if (bytes.empty() || bytes.size() > static_cast<std::size_t>(INT32_MAX)) {
        throw InputError(name + ": not a PNG or JPEG image (" + std::to_string(bytes.size()) +
                         " bytes)");
    }
    if (!stbi_info_from_memory(bytes.data(), static_cast<int>(bytes.size()), &width, &height,
                               &channels)) {
        throw InputError(name + ": not a PNG or JPEG image (" + stbi_failure_reason() + ")");
    }
    // Refuse what the bytes cannot hold before stb allocates it: zlib (PNG) packs at most
    // about 1032 bytes into one, and stb decodes to 3 bytes per texel.
    const std::uint64_t texels =
        static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
    if (texels > (1ull << 28) ||
        3 * texels > 1032 * static_cast<std::uint64_t>(bytes.size()) + 65536) {
        throw InputError(name + ": an image of " + std::to_string(width) + "x" +
                         std::to_string(height) + " texels does not fit in its " +
                         std::to_string(bytes.size()) + " bytes");
    }
    unsigned char* data = stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()),
                                                &width, &height, &channels, 3);
    if (!data) {
        throw InputError(name + ": cannot decode the image (" + stbi_failure_reason() + ")");
    }
    Image image = decode_8bit(data, width, height);
    stbi_image_free(data);
    return image;
}

Image read_texture_image(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw InputError(path.string() + ": no such texture file");
    }
    const std::string ext = lower_extension(path);
    if (ext == ".exr") return read_exr(path);
    if (ext == ".png") {
        const Picture p = read_png(path);
        return decode_8bit(p.rgb.data(), p.width, p.height);
    }
    if (ext == ".jpg" || ext == ".jpeg") return read_jpeg(path);
    throw InputError(path.string() + ": unsupported texture format " + in_quotes(ext) +
                     " (expected .png, .jpg, .jpeg or .exr)");
}

Vec2 plane_barycentric(const Point3& q, const Point3& a, const Point3& b, const Point3& c) {
    // Normal equations of q - a = b1 (b - a) + b2 (c - a) (Ericson, Real-Time Collision
    // Detection, 3.4).
    const Eigen::Vector3d e1 = (b - a).cast<double>(), e2 = (c - a).cast<double>();
    const Eigen::Vector3d w = (q - a).cast<double>();
    const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2);
    const double w1 = w.dot(e1), w2 = w.dot(e2);
    const double det = d11 * d22 - d12 * d12;
    if (!(std::fabs(det) > 0.0)) return Vec2::Zero();
    return Vec2(static_cast<float>((d22 * w1 - d12 * w2) / det),
                static_cast<float>((d11 * w2 - d12 * w1) / det));
}

Vec2 sphere_uv(const Vec3& d) {
    const float u = 0.5f + std::atan2(d.x(), -d.z()) / (2.0f * k_pi);
    const float v = 1.0f - std::acos(std::clamp(d.y(), -1.0f, 1.0f)) / k_pi;
    return Vec2(u, v);
}

}  // namespace radbake::mesh
