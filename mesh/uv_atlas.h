#pragma once
// Lightmap UVs: the patches of a PatchMesh grouped into charts, each chart flattened (planar
// regions projected onto their plane, curved regions unwrapped by LSCM, mesh/lscm.h) and packed
// into square atlas pages. docs/lightmaps.md explains the choices.
#include <array>
#include <cstdint>
#include <vector>

#include "mesh/math.h"
#include "mesh/patches.h"

namespace radbake::mesh {

struct AtlasOptions {
    /// World units (scene units) per texel; 0: the smallest size (within 2%) at which every
    /// chart fits one page.
    float texel_size = 0.0f;
    int page_size = 1024;  ///< texels per side of every page, even, in [8, 8192]
    /// Texels of gutter on every side of a chart (2 * padding between two charts' surfaces);
    /// 2 keeps bilinear lookups at mip levels 0 and 1 inside the chart's own rectangle.
    int padding = 2;
};

enum class ChartKind : std::uint8_t { planar, lscm, projected };

/// A chart's place in the atlas: its rectangle [x0, x1) x [y0, y1) of texels on `page`, whose
/// corners are even so that mip level 1 does not straddle two charts.
struct Chart {
    ChartKind kind = ChartKind::planar;
    std::uint32_t page = 0;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    std::uint32_t patch_count = 0;
};

struct UvAtlas {
    AtlasOptions options;  ///< texel_size resolved
    int pages = 0;
    std::vector<Chart> charts;
    std::vector<std::uint32_t> patch_chart;  ///< per patch: index into charts
    /// Per patch, per corner: texel coordinates on its chart's page (x right, y down; texel
    /// (i, j) covers [i, i + 1) x [j, j + 1), its centre at (i + 0.5, j + 0.5)). Corners that
    /// share a position and a chart share their coordinates.
    std::vector<std::array<Vec2, 3>> corner_texels;
    /// Sum of the charts' UV areas over the pages' area, in [0, 1].
    double fill_rate = 0.0;

    std::size_t chart_count() const { return charts.size(); }
    /// glTF / OpenGL style normalised UV of a texel coordinate: (x / page_size, y / page_size).
    Vec2 normalised(const Vec2& texel) const { return texel / float(options.page_size); }
};

/// Makes the charts and packs them. Patches are joined into a chart across edges they share
/// (same object, same two positions) that are not contact lines (Patch::contact_edges): flat
/// where their normals stay within 1 degree of the chart's first patch, otherwise (curved
/// surfaces) within 45 degrees of it, unwrapped by LSCM, or projected onto that patch's plane
/// when LSCM cannot (not a disk, or a flipped triangle). Deterministic. Throws InputError when
/// the options are out of range, a chart does not fit one page at the given texel size, or the
/// pages would hold more than 2^26 texels in all.
UvAtlas make_uv_atlas(const PatchMesh& patches, const AtlasOptions& options);

}  // namespace radbake::mesh
