#include "mesh/uv_atlas.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "mesh/errors.h"
#include "mesh/scene_loader.h"

namespace radbake::mesh {
namespace {

PatchMesh cornell_patches(std::size_t count) {
    PatchOptions options;
    options.target_count = count;
    return make_patches(load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json"), options);
}

/// A diffuse unit sphere at the origin, its patches a geodesic sphere.
PatchMesh sphere_patches(std::size_t count) {
    Scene scene;
    Material grey;
    grey.name = "grey";
    scene.materials = {grey};
    Sphere sphere;
    sphere.name = "ball";
    sphere.radius = 1;
    scene.spheres = {sphere};
    PatchOptions options;
    options.target_count = count;
    return make_patches(scene, options);
}

double signed_area(const Vec2& a, const Vec2& b, const Vec2& c) {
    return 0.5 *
           (double(b.x() - a.x()) * (c.y() - a.y()) - double(b.y() - a.y()) * (c.x() - a.x()));
}

/// Strictly inside the triangle (either winding), by a margin that ignores shared edges.
bool strictly_inside(const Vec2& q, const std::array<Vec2, 3>& t) {
    const double area = signed_area(t[0], t[1], t[2]);
    const double s = area > 0 ? 1 : -1;
    const double eps = 1e-4 * std::abs(area) + 1e-9;
    return s * signed_area(t[0], t[1], q) > eps && s * signed_area(t[1], t[2], q) > eps &&
           s * signed_area(t[2], t[0], q) > eps;
}

/// Every patch in exactly one chart, each chart's UVs inside its rectangle less the padding,
/// rectangles on their page and disjoint, no two triangles of a page covering the same point
/// (tested on a grid of 4 x 4 points per texel).
void expect_atlas_invariants(const PatchMesh& mesh, const UvAtlas& atlas) {
    ASSERT_EQ(atlas.patch_chart.size(), mesh.patches.size());
    ASSERT_EQ(atlas.corner_texels.size(), mesh.patches.size());
    std::vector<std::uint32_t> counted(atlas.charts.size(), 0);
    for (const std::uint32_t c : atlas.patch_chart) {
        ASSERT_LT(c, atlas.charts.size());
        ++counted[c];
    }
    const int n = atlas.options.page_size, pad = atlas.options.padding;
    for (std::size_t c = 0; c < atlas.charts.size(); ++c) {
        const Chart& chart = atlas.charts[c];
        EXPECT_EQ(counted[c], chart.patch_count) << "chart " << c;
        EXPECT_GT(counted[c], 0u) << "chart " << c;
        EXPECT_LT(chart.page, std::uint32_t(atlas.pages));
        EXPECT_TRUE(chart.x0 >= 0 && chart.y0 >= 0 && chart.x1 <= n && chart.y1 <= n);
        EXPECT_TRUE(chart.x0 % 2 == 0 && chart.y0 % 2 == 0 && chart.x1 % 2 == 0 &&
                    chart.y1 % 2 == 0);
        for (std::size_t d = c + 1; d < atlas.charts.size(); ++d) {
            const Chart& o = atlas.charts[d];
            const bool apart = o.page != chart.page || o.x0 >= chart.x1 || chart.x0 >= o.x1 ||
                               o.y0 >= chart.y1 || chart.y0 >= o.y1;
            EXPECT_TRUE(apart) << "charts " << c << " and " << d << " overlap";
        }
    }
    for (std::size_t p = 0; p < mesh.patches.size(); ++p) {
        const Chart& chart = atlas.charts[atlas.patch_chart[p]];
        for (const Vec2& t : atlas.corner_texels[p]) {
            EXPECT_GE(t.x(), chart.x0 + pad - 1e-3f);
            EXPECT_LE(t.x(), chart.x1 - pad + 1e-3f);
            EXPECT_GE(t.y(), chart.y0 + pad - 1e-3f);
            EXPECT_LE(t.y(), chart.y1 - pad + 1e-3f);
        }
    }
    std::vector<std::vector<std::uint8_t>> cover(atlas.pages,
                                                 std::vector<std::uint8_t>(16 * n * n, 0));
    std::size_t overlaps = 0;
    for (std::size_t p = 0; p < mesh.patches.size(); ++p) {
        const auto& t = atlas.corner_texels[p];
        auto& page = cover[atlas.charts[atlas.patch_chart[p]].page];
        const Vec2 lo = 4 * t[0].cwiseMin(t[1]).cwiseMin(t[2]);
        const Vec2 hi = 4 * t[0].cwiseMax(t[1]).cwiseMax(t[2]);
        for (int j = std::max(0, int(lo.y())); j <= std::min(4 * n - 1, int(hi.y())); ++j)
            for (int i = std::max(0, int(lo.x())); i <= std::min(4 * n - 1, int(hi.x())); ++i)
                if (strictly_inside(Vec2((i + 0.5f) / 4, (j + 0.5f) / 4), t) &&
                    page[std::size_t(j) * 4 * n + i]++ > 0)
                    ++overlaps;
    }
    EXPECT_EQ(overlaps, 0u);
    EXPECT_GT(atlas.fill_rate, 0.0);
    EXPECT_LE(atlas.fill_rate, 1.0);
}

TEST(UvAtlas, CornellChartsAreFlatAndKeepAreas) {
    const PatchMesh mesh = cornell_patches(2000);
    AtlasOptions options;
    options.page_size = 256;
    const UvAtlas atlas = make_uv_atlas(mesh, options);
    expect_atlas_invariants(mesh, atlas);
    EXPECT_EQ(atlas.pages, 1);
    // The box has 5 walls, a lamp and 10 block faces: every chart is planar, and a chart has
    // at least one of them.
    EXPECT_GE(atlas.charts.size(), 16u);
    for (const Chart& c : atlas.charts) EXPECT_EQ(c.kind, ChartKind::planar);
    // A flat projection keeps areas: texel area = surface area / texel_size^2.
    const float l = atlas.options.texel_size;
    for (std::size_t p = 0; p < mesh.patches.size(); ++p) {
        const auto& t = atlas.corner_texels[p];
        EXPECT_NEAR(std::abs(signed_area(t[0], t[1], t[2])) * l * l, mesh.patches[p].area,
                    1e-3 * mesh.patches[p].area + 1e-2);
    }
    // The default texel size is the smallest (within 2%) that fits one page.
    AtlasOptions finer = options;
    finer.texel_size = atlas.options.texel_size / 1.03f;
    EXPECT_GT(make_uv_atlas(mesh, finer).pages, 1);
}

TEST(UvAtlas, ExplicitTexelSizeMakesPages) {
    const PatchMesh mesh = cornell_patches(500);
    AtlasOptions options;
    options.page_size = 128;
    options.texel_size = 4;  // the back wall alone is 139 texels wide: more than a page
    EXPECT_THROW(make_uv_atlas(mesh, options), InputError);
    options.texel_size = 5;
    const UvAtlas atlas = make_uv_atlas(mesh, options);
    expect_atlas_invariants(mesh, atlas);
    EXPECT_GT(atlas.pages, 1);
    EXPECT_FLOAT_EQ(atlas.options.texel_size, 5.0f);
}

TEST(UvAtlas, SphereIsUnwrappedByLscmWithoutFolds) {
    const PatchMesh mesh = sphere_patches(2000);
    AtlasOptions options;
    options.page_size = 256;
    const UvAtlas atlas = make_uv_atlas(mesh, options);
    expect_atlas_invariants(mesh, atlas);
    std::size_t lscm = 0;
    for (const Chart& c : atlas.charts) lscm += c.kind == ChartKind::lscm;
    EXPECT_GE(lscm, 2u);                  // a sphere is no disk: at least two charts
    EXPECT_LE(atlas.charts.size(), 40u);  // 45-degree caps, not one chart per facet
    // No triangle is flipped against its chart's others; LSCM is close to conformal on a
    // sphere cap, so each triangle keeps its area within a factor 3.
    std::vector<int> positive(atlas.charts.size(), 0), negative(atlas.charts.size(), 0);
    const float l = atlas.options.texel_size;
    for (std::size_t p = 0; p < mesh.patches.size(); ++p) {
        const auto& t = atlas.corner_texels[p];
        const double a = signed_area(t[0], t[1], t[2]);
        (a > 0 ? positive : negative)[atlas.patch_chart[p]] += 1;
        const double ratio = std::abs(a) * l * l / mesh.patches[p].area;
        EXPECT_TRUE(ratio > 1.0 / 3 && ratio < 3) << "patch " << p << ": " << ratio;
    }
    for (std::size_t c = 0; c < atlas.charts.size(); ++c)
        EXPECT_TRUE(positive[c] == 0 || negative[c] == 0) << "chart " << c;
}

TEST(UvAtlas, SameInputSameAtlas) {
    const PatchMesh mesh = sphere_patches(500);
    AtlasOptions options;
    options.page_size = 128;
    const UvAtlas a = make_uv_atlas(mesh, options), b = make_uv_atlas(mesh, options);
    EXPECT_EQ(a.options.texel_size, b.options.texel_size);
    ASSERT_EQ(a.corner_texels.size(), b.corner_texels.size());
    for (std::size_t p = 0; p < a.corner_texels.size(); ++p)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(a.corner_texels[p][k], b.corner_texels[p][k]);
    // Made again at the resolved texel size (as read_lightmap does), the atlas is the same.
    options.texel_size = a.options.texel_size;
    const UvAtlas c = make_uv_atlas(mesh, options);
    EXPECT_EQ(c.pages, 1);
    for (std::size_t p = 0; p < a.corner_texels.size(); ++p)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(a.corner_texels[p][k], c.corner_texels[p][k]);
}

TEST(UvAtlas, BadOptionsAreInputErrors) {
    const PatchMesh mesh = sphere_patches(100);
    for (const auto& [texel, page, pad] : {std::tuple{-1.0f, 1024, 2},
                                           {0.0f, 7, 2},
                                           {0.0f, 1023, 2},
                                           {0.0f, 1024, 0},
                                           {0.0f, 16384, 2},
                                           {1e-4f, 1024, 2}}) {
        AtlasOptions o;
        o.texel_size = texel;
        o.page_size = page;
        o.padding = pad;
        EXPECT_THROW(make_uv_atlas(mesh, o), InputError);
    }
    EXPECT_THROW(make_uv_atlas(PatchMesh{}, AtlasOptions{}), InputError);
}

}  // namespace
}  // namespace radbake::mesh
