#include "radiosity/lightmap.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "mesh/fnv1a.h"
#include "radiosity/gltf_writer.h"

namespace radbake::radiosity {
namespace {

/// A texel whose square overlaps a triangle lies within half a diagonal of it.
constexpr float k_half_diagonal = 0.70710678f;

/// Barycentrics (b1, b2) of the point of triangle (a, b, c) nearest q, and its distance.
struct Nearest {
    float b1, b2, distance;
};

Nearest nearest_on_triangle(const Vec2& q, const Vec2& a, const Vec2& b, const Vec2& c) {
    const Vec2 e1 = b - a, e2 = c - a, d = q - a;
    const float det = e1.x() * e2.y() - e1.y() * e2.x();
    if (det != 0) {
        const float b1 = (d.x() * e2.y() - d.y() * e2.x()) / det;
        const float b2 = (e1.x() * d.y() - e1.y() * d.x()) / det;
        if (b1 >= 0 && b2 >= 0 && b1 + b2 <= 1) return {b1, b2, 0.0f};
    }
    // Outside (or degenerate): the nearest point of the three edges.
    Nearest best{0, 0, std::numeric_limits<float>::infinity()};
    const Vec2 corners[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
        const Vec2 &p = corners[k], &r = corners[(k + 1) % 3];
        const Vec2 e = r - p;
        const float length2 = e.squaredNorm();
        const float t = length2 > 0 ? std::clamp((q - p).dot(e) / length2, 0.0f, 1.0f) : 0.0f;
        const float distance = (p + t * e - q).norm();
        if (distance < best.distance) {
            // Barycentric weights of corners k and k + 1 are 1 - t and t.
            float w[3] = {0, 0, 0};
            w[k] = 1 - t;
            w[(k + 1) % 3] = t;
            best = {w[1], w[2], distance};
        }
    }
    return best;
}

/// The value a texel stores for a point of `patch` (front side).
Rgb texel_value(const Bake& bake, std::size_t patch, float b1, float b2, LightmapContent content) {
    const Rgb radiance = interpolate_radiance(bake.vertices, patch, 0, b1, b2).cwiseMax(0.0f);
    if (content == LightmapContent::radiance) return radiance;
    const mesh::Patch& p = bake.patches.patches[patch];
    const Rgb reflected = (k_pi * radiance - p.emittance).cwiseMax(0.0f);
    Rgb irradiance = Rgb::Zero();
    for (int c = 0; c < 3; ++c)
        if (p.reflectance[c] > 0) irradiance[c] = reflected[c] / p.reflectance[c];
    return irradiance;
}

/// Writes every texel that overlaps a patch of the page (nearest such point of its chart).
void rasterise(const Bake& bake, const Lightmap& lightmap, std::uint32_t page, Image& image,
               std::vector<std::uint8_t>& written) {
    const mesh::UvAtlas& atlas = lightmap.atlas;
    std::vector<float> best(image.pixels.size(), std::numeric_limits<float>::infinity());
    for (std::size_t p = 0; p < atlas.patch_chart.size(); ++p) {
        const mesh::Chart& chart = atlas.charts[atlas.patch_chart[p]];
        if (chart.page != page) continue;
        const auto& t = atlas.corner_texels[p];
        const Vec2 lo = t[0].cwiseMin(t[1]).cwiseMin(t[2]);
        const Vec2 hi = t[0].cwiseMax(t[1]).cwiseMax(t[2]);
        const int i0 = std::max(chart.x0, int(std::floor(lo.x() - 0.5f)));
        const int i1 = std::min(chart.x1 - 1, int(std::ceil(hi.x() + 0.5f)));
        const int j0 = std::max(chart.y0, int(std::floor(lo.y() - 0.5f)));
        const int j1 = std::min(chart.y1 - 1, int(std::ceil(hi.y() + 0.5f)));
        for (int j = j0; j <= j1; ++j) {
            for (int i = i0; i <= i1; ++i) {
                const Vec2 centre(i + 0.5f, j + 0.5f);
                const Nearest n = nearest_on_triangle(centre, t[0], t[1], t[2]);
                const std::size_t texel = std::size_t(j) * image.width + i;
                if (n.distance > k_half_diagonal || !(n.distance < best[texel])) continue;
                best[texel] = n.distance;
                image.pixels[texel] = texel_value(bake, p, n.b1, n.b2, lightmap.content);
                written[texel] = 1;
            }
        }
    }
}

/// Fills each chart's unwritten texels, ring by ring, with the mean of their written
/// 8-neighbours inside the same rectangle, until the rectangle is full.
void dilate(const mesh::UvAtlas& atlas, std::uint32_t page, Image& image,
            std::vector<std::uint8_t>& written) {
    for (const mesh::Chart& chart : atlas.charts) {
        if (chart.page != page) continue;
        for (bool changed = true; changed;) {
            changed = false;
            std::vector<std::pair<std::size_t, Rgb>> ring;
            for (int j = chart.y0; j < chart.y1; ++j) {
                for (int i = chart.x0; i < chart.x1; ++i) {
                    const std::size_t texel = std::size_t(j) * image.width + i;
                    if (written[texel]) continue;
                    Rgb sum = Rgb::Zero();
                    int count = 0;
                    for (int dj = -1; dj <= 1; ++dj) {
                        for (int di = -1; di <= 1; ++di) {
                            const int x = i + di, y = j + dj;
                            if (x < chart.x0 || x >= chart.x1 || y < chart.y0 || y >= chart.y1)
                                continue;
                            const std::size_t q = std::size_t(y) * image.width + x;
                            if (!written[q]) continue;
                            sum += image.pixels[q];
                            ++count;
                        }
                    }
                    if (count > 0) ring.emplace_back(texel, sum / float(count));
                }
            }
            for (const auto& [texel, value] : ring) {
                image.pixels[texel] = value;
                written[texel] = 1;
                changed = true;
            }
        }
    }
}

/// FNV-1a of the atlas's chart per patch and texel coordinates per corner, as 16 hex digits:
/// read_lightmap checks that the atlas it makes again is the one the pages were written for.
std::string atlas_hash(const mesh::UvAtlas& atlas) {
    Fnv1a64 h;
    h.bytes(atlas.patch_chart.data(), atlas.patch_chart.size() * sizeof(std::uint32_t));
    for (const auto& corners : atlas.corner_texels)
        for (const Vec2& t : corners) h.bytes(t.data(), 2 * sizeof(float));
    return hash_text(h.value);
}

std::string page_name(int page, const char* extension) {
    return "lightmap-" + std::to_string(page) + extension;
}

constexpr const char* k_radiance_units =
    "front-side exitant radiance L = B / pi, linear Rec.709 RGB, W sr^-1 m^-2";
constexpr const char* k_irradiance_units =
    "front-side incident irradiance H, linear Rec.709 RGB, W m^-2 (L = rho H / pi + L_e)";

nlohmann::ordered_json lightmap_json(const Lightmap& lightmap) {
    using json = nlohmann::ordered_json;
    const mesh::UvAtlas& a = lightmap.atlas;
    json exr = json::array(), png = json::array();
    for (int p = 0; p < a.pages; ++p) {
        exr.push_back(page_name(p, ".exr"));
        png.push_back(page_name(p, ".png"));
    }
    std::size_t lscm = 0, projected = 0;
    for (const mesh::Chart& c : a.charts) {
        lscm += c.kind == mesh::ChartKind::lscm;
        projected += c.kind == mesh::ChartKind::projected;
    }
    return {{"content", std::string(lightmap_content_name(lightmap.content))},
            {"units",
             lightmap.content == LightmapContent::radiance ? k_radiance_units : k_irradiance_units},
            {"texel_size", a.options.texel_size},
            {"page_size", a.options.page_size},
            {"padding", a.options.padding},
            {"pages", a.pages},
            {"charts", a.charts.size()},
            {"lscm_charts", lscm},
            {"projected_charts", projected},
            {"fill_rate", a.fill_rate},
            {"atlas_hash", atlas_hash(a)},
            {"exr", exr},
            {"png", png},
            {"uv_set", "TEXCOORD_1 of baked.glb"}};
}

void write_text(const std::filesystem::path& file, const std::string& text) {
    write_atomically(file, [&](const std::filesystem::path& temporary) {
        write_file_bytes(temporary, text, file);
    });
}

/// The patches as the atlas sees them. Charts must not cross a contact line, but contact edges
/// are not kept in bake.bin: an edge whose two patches do not share their shading vertices at
/// both ends (a contact line, a crease, a material change) is taken as a chart boundary instead.
/// Derived from what bake.bin keeps, so the atlas made at bake time and the one the renderer
/// rebuilds from bake.bin are the same.
mesh::PatchMesh atlas_patches(const Bake& bake) {
    mesh::PatchMesh out = bake.patches;
    const auto& corners = bake.vertices.corners;
    if (corners.size() != out.patches.size()) return out;
    for (mesh::Patch& p : out.patches) p.contact_edges = 0;
    const std::vector<std::array<std::uint32_t, 3>> neighbours = mesh::edge_neighbours(out);
    for (std::size_t p = 0; p < out.patches.size(); ++p) {
        const auto& v = out.patches[p].vertices;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t q = neighbours[p][static_cast<std::size_t>(k)];
            if (q == mesh::k_no_neighbour || q < p) continue;
            int m = 0;  // the same edge in q
            while (m < 2 && neighbours[q][static_cast<std::size_t>(m)] != p) ++m;
            const auto corner_in_q = [&](std::uint32_t vertex) {
                int c = 0;
                while (c < 2 && out.patches[q].vertices[static_cast<std::size_t>(c)] != vertex) ++c;
                return corners[q][static_cast<std::size_t>(c)];
            };
            const bool shared = corners[p][k] == corner_in_q(v[k]) &&
                                corners[p][(k + 1) % 3] == corner_in_q(v[(k + 1) % 3]);
            if (shared) continue;
            out.patches[p].contact_edges |= std::uint8_t(1u << k);
            out.patches[q].contact_edges |= std::uint8_t(1u << m);
        }
    }
    return out;
}

}  // namespace

Lightmap make_lightmap(const Bake& bake, const LightmapOptions& options) {
    Lightmap lightmap;
    lightmap.atlas = mesh::make_uv_atlas(atlas_patches(bake), options.atlas);
    lightmap.content = options.content;
    const int size = lightmap.atlas.options.page_size;
    for (int page = 0; page < lightmap.atlas.pages; ++page) {
        Image image(size, size);
        std::vector<std::uint8_t> written(image.pixels.size(), 0);
        rasterise(bake, lightmap, std::uint32_t(page), image, written);
        dilate(lightmap.atlas, std::uint32_t(page), image, written);
        lightmap.pages.push_back(std::move(image));
    }
    return lightmap;
}

Rgb sample_bilinear(const Image& page, const Vec2& texel) {
    const float x = texel.x() - 0.5f, y = texel.y() - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const float tx = x - fx, ty = y - fy;
    const auto clamp_x = [&](float v) { return std::clamp(int(v), 0, page.width - 1); };
    const auto clamp_y = [&](float v) { return std::clamp(int(v), 0, page.height - 1); };
    const int x0 = clamp_x(fx), x1 = clamp_x(fx + 1), y0 = clamp_y(fy), y1 = clamp_y(fy + 1);
    return (1 - ty) * ((1 - tx) * page.at(x0, y0) + tx * page.at(x1, y0)) +
           ty * ((1 - tx) * page.at(x0, y1) + tx * page.at(x1, y1));
}

Rgb lightmap_radiance(const Lightmap& lightmap, const mesh::PatchMesh& patches, std::size_t patch,
                      float b1, float b2) {
    const auto& t = lightmap.atlas.corner_texels[patch];
    const Vec2 texel = (1 - b1 - b2) * t[0] + b1 * t[1] + b2 * t[2];
    const mesh::Chart& chart = lightmap.atlas.charts[lightmap.atlas.patch_chart[patch]];
    const Rgb value = sample_bilinear(lightmap.pages[chart.page], texel);
    if (lightmap.content == LightmapContent::radiance) return value;
    const mesh::Patch& p = patches.patches[patch];
    return (p.reflectance * value + p.emittance) * k_inv_pi;
}

LightmapContent parse_lightmap_content(std::string_view name) {
    if (name == "radiance") return LightmapContent::radiance;
    if (name == "irradiance") return LightmapContent::irradiance;
    throw InputError("lightmap content must be radiance or irradiance, got \"" + std::string(name) +
                     "\"");
}

std::string_view lightmap_content_name(LightmapContent content) {
    return content == LightmapContent::radiance ? "radiance" : "irradiance";
}

void write_lightmap(const Lightmap& lightmap, const Bake& bake, const std::filesystem::path& dir) {
    if (!std::filesystem::is_directory(dir))
        throw InputError(dir.string() + ": output folder does not exist");
    for (std::size_t p = 0; p < lightmap.pages.size(); ++p) {
        write_exr(lightmap.pages[p], dir / page_name(int(p), ".exr"), ExrPixels::half);
        write_png(to_srgb(lightmap.pages[p], 0.0f), dir / page_name(int(p), ".png"));
    }
    const nlohmann::ordered_json entry = lightmap_json(lightmap);
    nlohmann::ordered_json file = {{"format", "radbake lightmap"}, {"version", 1}};
    file.update(entry);
    write_text(dir / "lightmap.json", file.dump(2) + "\n");
    write_gltf(bake, dir / "baked.glb", &lightmap);

    const std::filesystem::path report = dir / "bake.json";
    if (std::filesystem::is_regular_file(report)) {
        std::ifstream in(report);
        nlohmann::ordered_json j = nlohmann::ordered_json::parse(in, nullptr, false);
        if (j.is_discarded() || !j.is_object())
            throw InputError(report.string() + ": not a JSON object, cannot add the lightmap");
        j["lightmap"] = entry;
        write_text(report, j.dump(2) + "\n");
    }
}

Lightmap read_lightmap(const Bake& bake, const std::filesystem::path& dir) {
    const std::filesystem::path file = dir / "lightmap.json";
    if (!std::filesystem::is_regular_file(file))
        throw InputError(file.string() + ": no such file (bake with --lightmap)");
    std::ifstream in(file);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    LightmapOptions options;
    int pages = 0;
    std::string hash;
    try {
        if (j.is_discarded() || j.value("format", "") != "radbake lightmap")
            throw InputError("not a radbake lightmap file");
        options.content = parse_lightmap_content(j.at("content").get<std::string>());
        options.atlas.texel_size = j.at("texel_size").get<float>();
        options.atlas.page_size = j.at("page_size").get<int>();
        options.atlas.padding = j.at("padding").get<int>();
        pages = j.at("pages").get<int>();
        hash = j.at("atlas_hash").get<std::string>();
        if (!(options.atlas.texel_size > 0)) throw InputError("texel_size must be positive");
    } catch (const nlohmann::json::exception& e) {
        throw InputError(file.string() + ": " + e.what());
    } catch (const InputError& e) {
        throw InputError(file.string() + ": " + e.what());
    }
    Lightmap lightmap;
    try {
        lightmap.atlas = mesh::make_uv_atlas(atlas_patches(bake), options.atlas);
    } catch (const InputError& e) {
        throw InputError(file.string() + ": " + e.what());
    }
    lightmap.content = options.content;
    if (lightmap.atlas.pages != pages)
        throw InputError(file.string() + ": " + std::to_string(pages) +
                         " pages, but the bake's patches make " +
                         std::to_string(lightmap.atlas.pages) + " (made for another bake?)");
    if (atlas_hash(lightmap.atlas) != hash)
        throw InputError(file.string() + ": atlas_hash " + hash +
                         " differs from the atlas of the bake's patches (made for another bake?)");
    for (int p = 0; p < pages; ++p) {
        const std::filesystem::path exr = dir / page_name(p, ".exr");
        Image image = read_exr(exr);
        if (image.width != options.atlas.page_size || image.height != options.atlas.page_size)
            throw InputError(exr.string() + ": not " + std::to_string(options.atlas.page_size) +
                             " texels square as lightmap.json says");
        check_finite(image, exr);
        lightmap.pages.push_back(std::move(image));
    }
    return lightmap;
}

}  // namespace radbake::radiosity
