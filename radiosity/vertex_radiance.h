#pragma once
// Patch radiosity averaged to shading vertices for smooth (Gouraud) shading of the bake.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mesh/math.h"
#include "mesh/patches.h"

namespace radbake::radiosity {

/// A shading vertex at a T-vertex of an adaptive mesh: its values are those of the coarse edge
/// it lies on, (1 - t) value(end0) + t value(end1).
struct TAnchor {
    std::uint32_t vertex, end0, end1;
    float t;
};

/// Smooth shading data. A patch-mesh vertex becomes one shading vertex per group of its patches
/// that are joined across edges of the same material with a dihedral angle up to the crease
/// angle and not on a contact line (Patch::contact_edges); so shading is continuous inside such
/// a group and splits at material boundaries, creases and contact lines.
struct VertexRadiance {
    std::vector<std::array<std::uint32_t, 3>> corners;  ///< per patch: shading vertex per corner
    std::vector<Point3> positions;                      ///< per shading vertex
    /// Per shading vertex, W sr^-1 m^-2 (= B / pi): area-weighted mean over its patches.
    std::vector<Rgb> radiance_front, radiance_back;
    std::vector<Rgb> indirect_front, indirect_back;  ///< the same for the indirect part only
    /// Per shading vertex: the patch-mesh vertex it splits (PatchMesh::positions index).
    std::vector<std::uint32_t> source_vertex;
    /// T-vertices (adaptive meshes only), coarse before fine; not stored in bake files, whose
    /// vertex values already include them.
    std::vector<TAnchor> anchors;
};

/// Groups the corners of `patches` into shading vertices (see VertexRadiance).
/// `crease_angle_degrees` in [0, 180]; two patches whose unit normals differ by more are split.
VertexRadiance make_shading_vertices(const mesh::PatchMesh& patches, float crease_angle_degrees);

/// Fills the radiance arrays of `vertices` (made by make_shading_vertices for `patches`) from
/// per-unknown radiosity and indirect radiosity (W/m^2; unknown 2 * patch + side).
void average_to_vertices(const mesh::PatchMesh& patches, std::span<const Rgb> radiosity,
                         std::span<const Rgb> indirect, VertexRadiance& vertices);

/// Gives every T-vertex its coarse edge's interpolated values (all four arrays), coarse before
/// fine; average_to_vertices ends with it, and so does anything that sets vertex values itself.
void apply_anchors(VertexRadiance& vertices);

/// Both steps. Throws InputError when the crease angle is outside [0, 180] or the array sizes
/// do not match the patch mesh.
VertexRadiance compute_vertex_radiance(const mesh::PatchMesh& patches,
                                       std::span<const Rgb> radiosity,
                                       std::span<const Rgb> indirect, float crease_angle_degrees);

/// Radiance of one side (0 front, 1 back) at barycentrics (b1, b2) of `patch`, p = (1-b1-b2) v0 +
/// b1 v1 + b2 v2: linear interpolation of the shading vertices; `indirect_only` for that part.
Rgb interpolate_radiance(const VertexRadiance& vertices, std::size_t patch, int side, float b1,
                         float b2, bool indirect_only = false);

}  // namespace radbake::radiosity
