#include "mesh/uv_atlas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <tuple>

#include "mesh/errors.h"
#include "mesh/lscm.h"

namespace radbake::mesh {
namespace {

constexpr std::uint32_t k_none = k_no_neighbour;
/// Normals within this angle of a chart's first patch make a flat chart (projected): the
/// projection shrinks lengths by at most 1 - cos(1 degree) = 1.5e-4.
const float k_planar_cos = std::cos(1.0f * k_pi / 180.0f);
/// Curved charts keep normals within 45 degrees of their first patch, so that the fallback
/// projection onto its plane stays one-to-one on convex and gently curved surfaces.
const float k_curved_cos = std::cos(45.0f * k_pi / 180.0f);
/// A flat chart with fewer patches than this is a facet of a curved surface (a geodesic sphere's
/// triangles) unless no neighbour continues it within 20 degrees.
constexpr std::size_t k_min_planar_patches = 8;
const float k_continues_cos = std::cos(20.0f * k_pi / 180.0f);
/// At most 2^26 texels in all (64 pages of 1024^2): as float RGB, 805 MB while the lightmap is
/// made.
constexpr double k_max_texels = double(1 << 26);

/// Patches reachable from `seed` through unassigned neighbours whose normals are within
/// acos(min_cos) of the seed's, in breadth-first order.
std::vector<std::uint32_t> grow(const PatchMesh& mesh,
                                const std::vector<std::array<std::uint32_t, 3>>& neighbours,
                                const std::vector<std::uint32_t>& chart_of,
                                std::vector<std::uint8_t>& visited, std::uint32_t seed,
                                float min_cos, const std::vector<std::uint8_t>* allowed) {
    const Vec3 n = mesh.patches[seed].normal;
    std::vector<std::uint32_t> region{seed};
    visited[seed] = 1;
    for (std::size_t i = 0; i < region.size(); ++i) {
        for (const std::uint32_t q : neighbours[region[i]]) {
            if (q == k_none || visited[q] || chart_of[q] != k_none) continue;
            if (allowed && !(*allowed)[q]) continue;
            if (mesh.patches[q].normal.dot(n) < min_cos) continue;
            visited[q] = 1;
            region.push_back(q);
        }
    }
    for (const std::uint32_t p : region) visited[p] = 0;
    return region;
}

/// A chart before packing: its patches, the positions they use and those positions' UVs in
/// scene units.
struct FlatChart {
    ChartKind kind = ChartKind::planar;
    std::vector<std::uint32_t> patches;
    std::vector<std::uint32_t> positions;               ///< PatchMesh::positions indices
    std::vector<std::array<std::uint32_t, 3>> corners;  ///< per patch: indices into positions
    std::vector<Vec2> uv;                               ///< per position, scene units
    Vec2 size = Vec2::Zero();                           ///< bounding box, uv starts at (0, 0)
};

void index_positions(const PatchMesh& mesh, FlatChart& chart) {
    std::map<std::uint32_t, std::uint32_t> local;
    for (const std::uint32_t p : chart.patches) {
        std::array<std::uint32_t, 3> c{};
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = mesh.patches[p].vertices[k];
            const auto [it, added] = local.emplace(v, std::uint32_t(chart.positions.size()));
            if (added) chart.positions.push_back(v);
            c[k] = it->second;
        }
        chart.corners.push_back(c);
    }
}

/// Orthonormal tangents of the plane with unit normal n.
std::pair<Vec3, Vec3> plane_basis(const Vec3& n) {
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(n[a]) < std::abs(n[axis])) axis = a;
    const Vec3 t = n.cross(Vec3::Unit(axis)).normalized();
    return {t, n.cross(t)};
}

void project(const PatchMesh& mesh, const Vec3& n, FlatChart& chart) {
    const auto [t, b] = plane_basis(n);
    chart.uv.clear();
    for (const std::uint32_t v : chart.positions) {
        const Point3& p = mesh.positions[v];
        chart.uv.emplace_back(p.dot(t), p.dot(b));
    }
}

double signed_area(const Vec2& a, const Vec2& b, const Vec2& c) {
    return 0.5 *
           (double(b.x() - a.x()) * (c.y() - a.y()) - double(b.y() - a.y()) * (c.x() - a.x()));
}

/// LSCM, scaled to the chart's surface area; false (uv untouched) when LSCM fails or flips a
/// triangle against the others.
bool unwrap(const PatchMesh& mesh, FlatChart& chart) {
    std::vector<Point3> points;
    for (const std::uint32_t v : chart.positions) points.push_back(mesh.positions[v]);
    std::vector<Vec2> uv = lscm_unwrap(points, chart.corners);
    if (uv.empty()) return false;
    double area_uv = 0, area_3d = 0;
    int positive = 0, negative = 0;
    for (std::size_t i = 0; i < chart.corners.size(); ++i) {
        const auto& c = chart.corners[i];
        const double a = signed_area(uv[c[0]], uv[c[1]], uv[c[2]]);
        (a > 0 ? positive : negative) += 1;
        area_uv += std::abs(a);
        area_3d += mesh.patches[chart.patches[i]].area;
    }
    if ((positive > 0 && negative > 0) || !(area_uv > 0)) return false;
    const float scale = static_cast<float>(std::sqrt(area_3d / area_uv));
    for (Vec2& p : uv) p *= scale;
    if (negative > 0) {  // mirrored: flip v so that the chart keeps its winding
        for (Vec2& p : uv) p.y() = -p.y();
    }
    chart.uv = std::move(uv);
    return true;
}

/// Rotates the chart's UVs to the smallest bounding box among the directions of its longest
/// edges, and moves its corner to (0, 0).
void orient(FlatChart& chart) {
    std::vector<std::pair<float, Vec2>> edges;
    for (const auto& c : chart.corners) {
        for (int k = 0; k < 3; ++k) {
            const Vec2 d = chart.uv[c[(k + 1) % 3]] - chart.uv[c[k]];
            edges.emplace_back(-d.squaredNorm(), d);
        }
    }
    const std::size_t keep = std::min<std::size_t>(edges.size(), 16);
    std::partial_sort(edges.begin(), edges.begin() + keep, edges.end(),
                      [](const auto& a, const auto& b) { return a.first < b.first; });
    Eigen::Matrix2f best = Eigen::Matrix2f::Identity();
    double best_area = std::numeric_limits<double>::infinity();
    for (std::size_t e = 0; e <= keep; ++e) {
        Eigen::Matrix2f r = Eigen::Matrix2f::Identity();
        if (e < keep) {
            const Vec2 d = edges[e].second.normalized();
            if (!d.allFinite()) continue;
            r << d.x(), d.y(), -d.y(), d.x();
        }
        Vec2 lo = Vec2::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
        for (const Vec2& p : chart.uv) {
            const Vec2 q = r * p;
            lo = lo.cwiseMin(q);
            hi = hi.cwiseMax(q);
        }
        const double area = double(hi.x() - lo.x()) * (hi.y() - lo.y());
        if (area < best_area * (1 - 1e-6)) {
            best_area = area;
            best = r;
        }
    }
    Vec2 lo = Vec2::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
    for (Vec2& p : chart.uv) {
        p = best * p;
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    for (Vec2& p : chart.uv) p -= lo;
    chart.size = hi - lo;
}

std::vector<FlatChart> make_charts(const PatchMesh& mesh) {
    const auto neighbours = edge_neighbours(mesh);
    const std::size_t n = mesh.patches.size();
    std::vector<std::uint32_t> chart_of(n, k_none);
    std::vector<std::uint8_t> visited(n, 0), curved(n, 0);
    std::vector<FlatChart> charts;
    for (std::uint32_t seed = 0; seed < n; ++seed) {
        if (chart_of[seed] != k_none || curved[seed]) continue;
        std::vector<std::uint32_t> region =
            grow(mesh, neighbours, chart_of, visited, seed, k_planar_cos, nullptr);
        bool planar = region.size() >= k_min_planar_patches;
        if (!planar) {
            // Small: a facet of a curved surface unless nothing continues it smoothly.
            planar = true;
            const Vec3 normal = mesh.patches[seed].normal;
            for (const std::uint32_t p : region)
                for (const std::uint32_t q : neighbours[p])
                    if (q != k_none && std::find(region.begin(), region.end(), q) == region.end() &&
                        mesh.patches[q].normal.dot(normal) >= k_continues_cos)
                        planar = false;
        }
        if (!planar) {
            for (const std::uint32_t p : region) curved[p] = 1;
            continue;
        }
        FlatChart chart;
        chart.patches = std::move(region);
        for (const std::uint32_t p : chart.patches) chart_of[p] = std::uint32_t(charts.size());
        index_positions(mesh, chart);
        project(mesh, mesh.patches[seed].normal, chart);
        charts.push_back(std::move(chart));
    }
    for (std::uint32_t seed = 0; seed < n; ++seed) {
        if (chart_of[seed] != k_none) continue;
        FlatChart chart;
        chart.patches = grow(mesh, neighbours, chart_of, visited, seed, k_curved_cos, &curved);
        for (const std::uint32_t p : chart.patches) chart_of[p] = std::uint32_t(charts.size());
        index_positions(mesh, chart);
        chart.kind = ChartKind::lscm;
        if (!unwrap(mesh, chart)) {
            chart.kind = ChartKind::projected;
            project(mesh, mesh.patches[seed].normal, chart);
        }
        charts.push_back(std::move(chart));
    }
    for (FlatChart& chart : charts) orient(chart);
    return charts;
}

int even_up(long long v) { return static_cast<int>(v + (v & 1)); }

/// Rectangle sizes (texels, padding included, even) of the charts at texel size `texel`;
/// empty when one does not fit a page.
std::vector<std::array<int, 2>> rect_sizes(const std::vector<FlatChart>& charts, double texel,
                                           const AtlasOptions& o) {
    std::vector<std::array<int, 2>> sizes;
    for (const FlatChart& c : charts) {
        const double w = std::max(1.0, std::ceil(c.size.x() / texel));
        const double h = std::max(1.0, std::ceil(c.size.y() / texel));
        if (!(w + 2 * o.padding <= o.page_size && h + 2 * o.padding <= o.page_size)) return {};
        sizes.push_back({even_up(static_cast<long long>(w) + 2 * o.padding),
                         even_up(static_cast<long long>(h) + 2 * o.padding)});
    }
    return sizes;
}

/// Shelf packing, tallest first: rows left to right, rows top to bottom, a new page when a row
/// does not fit. Fills x0..y1 and page of `out`; returns the page count, or 0 beyond max_pages.
int pack(const std::vector<std::array<int, 2>>& sizes, int page_size, int max_pages,
         std::vector<Chart>& out) {
    std::vector<std::uint32_t> order(sizes.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return std::tie(sizes[b][1], sizes[b][0], a) < std::tie(sizes[a][1], sizes[a][0], b);
    });
    out.assign(sizes.size(), Chart{});
    int page = 0, x = 0, y = 0, row = 0;
    for (const std::uint32_t i : order) {
        const auto [w, h] = sizes[i];
        if (x + w > page_size) {
            x = 0;
            y += row;
            row = 0;
        }
        if (y + h > page_size) {
            ++page;
            x = y = row = 0;
            if (page >= max_pages) return 0;
        }
        out[i].page = static_cast<std::uint32_t>(page);
        out[i].x0 = x;
        out[i].y0 = y;
        out[i].x1 = x + w;
        out[i].y1 = y + h;
        x += w;
        row = std::max(row, h);
    }
    return sizes.empty() ? 0 : page + 1;
}

void check_options(const AtlasOptions& o) {
    if (!(o.texel_size >= 0) || !std::isfinite(o.texel_size))
        throw InputError("texel size must be a positive length, got " +
                         std::to_string(o.texel_size));
    if (o.page_size < 8 || o.page_size > 8192 || o.page_size % 2 != 0)
        throw InputError("lightmap page size must be even and in [8, 8192], got " +
                         std::to_string(o.page_size));
    if (o.padding < 1 || o.padding > 64)
        throw InputError("lightmap padding must be in [1, 64] texels, got " +
                         std::to_string(o.padding));
}

}  // namespace

UvAtlas make_uv_atlas(const PatchMesh& mesh, const AtlasOptions& options) {
    check_options(options);
    if (mesh.patches.empty()) throw InputError("no patches to make a lightmap atlas of");
    const std::vector<FlatChart> flat = make_charts(mesh);
    double area = 0;
    for (const Patch& p : mesh.patches) area += p.area;
    const double page_texels = double(options.page_size) * options.page_size;
    const int max_pages = static_cast<int>(k_max_texels / page_texels);

    UvAtlas atlas;
    atlas.options = options;
    std::vector<std::array<int, 2>> sizes;
    if (options.texel_size > 0) {
        if (area / (double(options.texel_size) * options.texel_size) > max_pages * page_texels)
            throw InputError("the lightmap would need more than " + std::to_string(max_pages) +
                             " pages (2^26 texels) at texel size " +
                             std::to_string(options.texel_size));
        sizes = rect_sizes(flat, options.texel_size, options);
        if (sizes.empty())
            throw InputError("a chart is larger than a lightmap page at texel size " +
                             std::to_string(options.texel_size) +
                             "; use a larger texel size or page size");
        atlas.pages = pack(sizes, options.page_size, max_pages, atlas.charts);
        if (atlas.pages == 0)
            throw InputError("the lightmap would need more than " + std::to_string(max_pages) +
                             " pages (2^26 texels)");
    } else {
        // The area alone needs at least sqrt(area / page_texels); grow by 2% until one page.
        double texel = std::sqrt(area / page_texels);
        for (int step = 0;; ++step, texel *= 1.02) {
            if (step > 2000 || !std::isfinite(texel))
                throw InputError("the charts do not fit one lightmap page");
            sizes = rect_sizes(flat, texel, options);
            if (!sizes.empty() && pack(sizes, options.page_size, 1, atlas.charts) == 1) break;
        }
        atlas.options.texel_size = static_cast<float>(texel);
        atlas.pages = 1;
    }

    const float texel = atlas.options.texel_size;
    atlas.patch_chart.assign(mesh.patches.size(), 0);
    atlas.corner_texels.assign(mesh.patches.size(), {});
    double uv_area = 0;
    for (std::size_t c = 0; c < flat.size(); ++c) {
        const FlatChart& f = flat[c];
        Chart& chart = atlas.charts[c];
        chart.kind = f.kind;
        chart.patch_count = static_cast<std::uint32_t>(f.patches.size());
        const Vec2 origin(float(chart.x0 + options.padding), float(chart.y0 + options.padding));
        for (std::size_t i = 0; i < f.patches.size(); ++i) {
            const std::uint32_t p = f.patches[i];
            atlas.patch_chart[p] = static_cast<std::uint32_t>(c);
            for (int k = 0; k < 3; ++k)
                atlas.corner_texels[p][k] = origin + f.uv[f.corners[i][k]] / texel;
            const auto& t = atlas.corner_texels[p];
            uv_area += std::abs(signed_area(t[0], t[1], t[2]));
        }
    }
    atlas.fill_rate = uv_area / (atlas.pages * page_texels);
    return atlas;
}

}  // namespace radbake::mesh
