#include "radiosity/lightmap.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "mesh/errors.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake_fixtures.h"
#include "scratch.h"

namespace radbake::radiosity {
namespace {

/// A bake of `scene`'s patches whose front-side vertex radiance is `field` of the position
/// (no solve): the lightmap's interpolation against a known function.
template <class Field>
Bake field_bake(const mesh::Scene& scene, std::size_t patches, Field field) {
    Bake bake;
    mesh::PatchOptions options;
    options.target_count = patches;
    bake.patches = mesh::make_patches(scene, options);
    const std::size_t n = bake.patches.patches.size();
    bake.radiosity.assign(2 * n, Rgb::Zero());
    bake.indirect.assign(2 * n, Rgb::Zero());
    bake.vertices = compute_vertex_radiance(bake.patches, bake.radiosity, bake.indirect, 30);
    for (std::size_t s = 0; s < bake.vertices.positions.size(); ++s)
        bake.vertices.radiance_front[s] = field(bake.vertices.positions[s]);
    return bake;
}

mesh::Scene cornell() { return mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json"); }

mesh::Scene unit_sphere() {
    mesh::Scene scene;
    mesh::Material grey;
    grey.name = "grey";
    scene.materials = {grey};
    mesh::Sphere sphere;
    sphere.radius = 1;
    scene.spheres = {sphere};
    return scene;
}

/// A real (small, quick) bake of the Cornell box.
Bake cornell_bake() {
    BakeOptions options;
    options.patches.target_count = 1500;
    options.form_factors.rays_per_patch = 64;
    return run_bake(cornell(), options);
}

LightmapOptions page(int size, int padding = 2) {
    LightmapOptions o;
    o.atlas.page_size = size;
    o.atlas.padding = padding;
    return o;
}

TEST(Lightmap, ConstantRadianceFillsTheWholeChartRectangle) {
    const Bake bake = one_patch_bake();
    const Lightmap lightmap = make_lightmap(bake, page(64));
    ASSERT_EQ(lightmap.pages.size(), 1u);
    const mesh::Chart& chart = lightmap.atlas.charts[0];
    const Image& image = lightmap.pages[0];
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const bool in = x >= chart.x0 && x < chart.x1 && y >= chart.y0 && y < chart.y1;
            EXPECT_NEAR(image.at(x, y)[0], in ? 0.3f : 0.0f, 1e-6f) << x << ", " << y;
        }
    }
    EXPECT_NEAR(lightmap_radiance(lightmap, bake.patches, 0, 0.2f, 0.3f)[1], 0.3f, 1e-6f);
}

TEST(Lightmap, LinearFieldIsInterpolatedExactlyInside) {
    // Radiance linear in position on the floor (y = 0): bilinear lookups of texels written at
    // their centres give it back; within a texel of a chart's border the nearest-point values
    // bend it by at most one texel's worth of its gradient.
    const auto field = [](const Point3& p) { return Rgb(1 + p.x() / 500, 2 - p.z() / 600, 1); };
    const Bake bake = field_bake(cornell(), 2000, field);
    const Lightmap lightmap = make_lightmap(bake, page(512));
    const float texel = lightmap.atlas.options.texel_size;
    const float gradient = 1.0f / 500;  // largest, per scene unit
    std::size_t inside = 0, points = 0;
    for (std::size_t p = 0; p < bake.patches.patches.size(); ++p) {
        const mesh::Patch& patch = bake.patches.patches[p];
        if (patch.normal.y() < 0.99f || patch.centroid.y() > 1) continue;  // floor only
        for (const auto& [b1, b2] : {std::pair{1 / 3.f, 1 / 3.f}, {0.1f, 0.1f}, {0.8f, 0.1f}}) {
            const auto& v = bake.patches.positions;
            const Point3 x = (1 - b1 - b2) * v[patch.vertices[0]] + b1 * v[patch.vertices[1]] +
                             b2 * v[patch.vertices[2]];
            const Rgb got = lightmap_radiance(lightmap, bake.patches, p, b1, b2);
            const float error = (got - field(x)).abs().maxCoeff();
            EXPECT_LE(error, 1.5f * gradient * texel) << "patch " << p;
            inside += error < 1e-4f;
            ++points;
        }
    }
    EXPECT_GT(2 * inside, points);  // most points are more than a texel inside
}

struct SeamReport {
    std::size_t seams = 0;         ///< chart seams: edges of two patches in different charts
    std::size_t smooth_seams = 0;  ///< those whose two sides share their shading vertices
    double worst_across = 0;       ///< smooth seams: mean |left - right| / mean(left, right)
    double worst_to_bake = 0;  ///< all seams, each side: mean |lightmap - bake| / local radiance
};

/// Measures every chart seam (an edge of two patches of different charts sharing its two
/// positions) at 7 points along it, through the lightmap's bilinear lookups on each side.
/// Across creases and material boundaries the bake itself is discontinuous, so the two sides
/// are compared with each other only where the bake is continuous (smooth seams); everywhere
/// each side is compared with the bake's own value on that side.
SeamReport seam_report(const Bake& bake, const Lightmap& lightmap) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<std::size_t, int>>>
        edges;
    for (std::size_t p = 0; p < bake.patches.patches.size(); ++p) {
        const auto& v = bake.patches.patches[p].vertices;
        for (int k = 0; k < 3; ++k) edges[std::minmax(v[k], v[(k + 1) % 3])].emplace_back(p, k);
    }
    // Barycentrics (b1, b2) of the point (1 - w) corner + w next.
    const auto bary = [](int corner, int next, float w) {
        float b[3] = {0, 0, 0};
        b[corner] = 1 - w;
        b[next] = w;
        return std::pair{b[1], b[2]};
    };
    SeamReport r;
    for (const auto& [edge, uses] : edges) {
        if (uses.size() != 2) continue;
        const auto [p, k] = uses[0];
        const auto [q, m] = uses[1];
        if (lightmap.atlas.patch_chart[p] == lightmap.atlas.patch_chart[q]) continue;
        ++r.seams;
        const auto& cp = bake.vertices.corners[p];
        const auto& cq = bake.vertices.corners[q];
        // The edge runs k -> k+1 in p and m+1 -> m in q (opposite windings).
        const bool smooth = cp[k] == cq[(m + 1) % 3] && cp[(k + 1) % 3] == cq[m];
        r.smooth_seams += smooth;
        double across = 0, level = 0, to_bake_p = 0, to_bake_q = 0, bake_p = 0, bake_q = 0;
        for (int i = 1; i < 8; ++i) {
            const float t = i / 8.0f;
            const auto [p1, p2] = bary(k, (k + 1) % 3, t);
            const auto [q1, q2] = bary((m + 1) % 3, m, t);
            const Rgb a = lightmap_radiance(lightmap, bake.patches, p, p1, p2);
            const Rgb b = lightmap_radiance(lightmap, bake.patches, q, q1, q2);
            const Rgb ba = interpolate_radiance(bake.vertices, p, 0, p1, p2);
            const Rgb bb = interpolate_radiance(bake.vertices, q, 0, q1, q2);
            across += (a - b).abs().mean();
            level += 0.5 * (a + b).mean();
            to_bake_p += (a - ba).abs().mean();
            to_bake_q += (b - bb).abs().mean();
            bake_p += ba.mean();
            bake_q += bb.mean();
        }
        if (smooth) r.worst_across = std::max(r.worst_across, across / std::max(level, 1e-12));
        // Relative to the local radiance (the mean of both sides, or the side's own when
        // brighter): beside the lit ceiling, the dark strip above the Cornell lamp is a
        // thousandth of it, and a thousandth of that would not show.
        const double local = std::max(0.5 * (bake_p + bake_q), 1e-12);
        r.worst_to_bake = std::max({r.worst_to_bake, to_bake_p / std::max(bake_p, local),
                                    to_bake_q / std::max(bake_q, local)});
    }
    return r;
}

TEST(Lightmap, SeamsAgreeOnTheSphere) {
    const auto field = [](const Point3& p) {
        return Rgb(1.5f + p.x(), 1.5f + 0.5f * p.y() * p.z(), 1.2f + 0.2f * p.z());
    };
    const Bake bake = field_bake(unit_sphere(), 3000, field);
    const SeamReport r = seam_report(bake, make_lightmap(bake, page(256)));
    EXPECT_GT(r.smooth_seams, 20u);
    EXPECT_LE(r.worst_across, 0.02) << r.smooth_seams << " seams";
    EXPECT_LE(r.worst_to_bake, 0.02);
}

// The Cornell box's charts are its flat faces, so its seams are the blocks' edges, creases
// where the bake itself changes: there each side's texels must give that side's bake values.
TEST(Lightmap, SeamsOfTheCornellBoxShowTheBakeOnBothSides) {
    const Bake bake = cornell_bake();
    const SeamReport r = seam_report(bake, make_lightmap(bake, page(512)));
    EXPECT_GT(r.seams, 20u);
    EXPECT_LE(r.worst_to_bake, 0.02) << r.seams << " seams";
    EXPECT_LE(r.worst_across, 0.02) << r.smooth_seams << " smooth seams";
    RecordProperty("seams", int(r.seams));
    RecordProperty("smooth_seams", int(r.smooth_seams));
    RecordProperty("worst_to_bake", std::to_string(r.worst_to_bake));
}

/// Taps of a bilinear lookup at `texel` (mip-0 coordinates) at mip level `level`, as mip-0
/// texel rectangles [x0, x1) x [y0, y1).
std::array<int, 4> footprint(const Vec2& texel, int level) {
    const float scale = float(1 << level);
    const int i = int(std::floor(texel.x() / scale - 0.5f));
    const int j = int(std::floor(texel.y() / scale - 0.5f));
    const int s = 1 << level;
    return {i * s, j * s, (i + 2) * s, (j + 2) * s};
}

/// Count of lookups (patch corners, edge midpoints and centroids) whose footprint at mip level
/// 0 or 1 (or only `level`) leaves their own chart's rectangle.
std::size_t gutter_violations(const Lightmap& lightmap,
                              std::initializer_list<int> levels = {0, 1}) {
    const mesh::UvAtlas& atlas = lightmap.atlas;
    std::size_t bad = 0;
    for (std::size_t p = 0; p < atlas.patch_chart.size(); ++p) {
        const mesh::Chart& c = atlas.charts[atlas.patch_chart[p]];
        const auto& t = atlas.corner_texels[p];
        const Vec2 points[7] = {t[0],
                                t[1],
                                t[2],
                                (t[0] + t[1]) / 2,
                                (t[1] + t[2]) / 2,
                                (t[2] + t[0]) / 2,
                                (t[0] + t[1] + t[2]) / 3};
        for (const Vec2& u : points)
            for (int level : levels) {
                const auto f = footprint(u, level);
                bad += f[0] < c.x0 || f[1] < c.y0 || f[2] > c.x1 || f[3] > c.y1;
            }
    }
    return bad;
}

TEST(Lightmap, GuttersKeepMipLevelsZeroAndOneInsideTheChart) {
    // Each shading vertex of the Cornell box belongs to one chart (walls are separate objects,
    // block faces meet at 90-degree creases): give every chart its own radiance, chart + 1.
    Bake bake = cornell_bake();
    const mesh::UvAtlas atlas = mesh::make_uv_atlas(bake.patches, page(512).atlas);
    std::vector<int> chart_of_vertex(bake.vertices.positions.size(), -1);
    for (std::size_t p = 0; p < atlas.patch_chart.size(); ++p)
        for (const std::uint32_t s : bake.vertices.corners[p]) {
            ASSERT_TRUE(chart_of_vertex[s] < 0 || chart_of_vertex[s] == int(atlas.patch_chart[p]));
            chart_of_vertex[s] = int(atlas.patch_chart[p]);
        }
    for (std::size_t s = 0; s < chart_of_vertex.size(); ++s)
        bake.vertices.radiance_front[s] = Rgb::Constant(float(chart_of_vertex[s] + 1));
    const Lightmap lightmap = make_lightmap(bake, page(512));
    EXPECT_EQ(gutter_violations(lightmap), 0u);
    // Every texel of a chart's rectangle holds that chart's value (written or dilated).
    for (std::size_t c = 0; c < lightmap.atlas.charts.size(); ++c) {
        const mesh::Chart& chart = lightmap.atlas.charts[c];
        std::size_t wrong = 0;
        for (int y = chart.y0; y < chart.y1; ++y)
            for (int x = chart.x0; x < chart.x1; ++x)
                wrong += std::abs(lightmap.pages[chart.page].at(x, y)[0] - float(c + 1)) >
                         1e-5f * float(c + 1);
        EXPECT_EQ(wrong, 0u) << "chart " << c;
    }
    // The check can fail: 2 texels of gutter do not protect mip level 2 (whose texels are 4
    // wide) of the charts whose rectangles start at an odd multiple of 2.
    EXPECT_GT(gutter_violations(lightmap, {2}), 0u);
}

TEST(Lightmap, IrradianceTurnsBackIntoRadiance) {
    const Bake bake = cornell_bake();
    LightmapOptions o = page(256);
    const Lightmap radiance = make_lightmap(bake, o);
    o.content = LightmapContent::irradiance;
    const Lightmap irradiance = make_lightmap(bake, o);
    for (std::size_t p = 0; p < bake.patches.patches.size(); p += 7) {
        const Rgb a = lightmap_radiance(radiance, bake.patches, p, 0.3f, 0.3f);
        const Rgb b = lightmap_radiance(irradiance, bake.patches, p, 0.3f, 0.3f);
        EXPECT_LE((a - b).abs().maxCoeff(), 1e-4f * (1 + a.maxCoeff())) << "patch " << p;
    }
    EXPECT_EQ(parse_lightmap_content("irradiance"), LightmapContent::irradiance);
    EXPECT_THROW(parse_lightmap_content("albedo"), InputError);
}

TEST(Lightmap, FilesRoundTripAtHalfPrecision) {
    const Bake bake = cornell_bake();
    const std::filesystem::path dir = radbake_test::scratch_dir() / "round-trip";
    std::filesystem::create_directories(dir);
    const Lightmap lightmap = make_lightmap(bake, page(256));
    write_lightmap(lightmap, bake, dir);
    const Lightmap read = read_lightmap(bake, dir);
    ASSERT_EQ(read.pages.size(), lightmap.pages.size());
    EXPECT_EQ(read.atlas.options.texel_size, lightmap.atlas.options.texel_size);
    for (std::size_t p = 0; p < read.atlas.corner_texels.size(); ++p)
        EXPECT_EQ(read.atlas.corner_texels[p][0], lightmap.atlas.corner_texels[p][0]);
    for (std::size_t i = 0; i < read.pages[0].pixels.size(); ++i) {
        const Rgb a = lightmap.pages[0].pixels[i], b = read.pages[0].pixels[i];
        // half: 11 significant bits
        EXPECT_LE((a - b).abs().maxCoeff(), a.abs().maxCoeff() / 1024 + 1e-7f) << i;
    }
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "lightmap-0.png"));
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "baked.glb"));
}

}  // namespace
}  // namespace radbake::radiosity
