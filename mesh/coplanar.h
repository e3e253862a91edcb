#pragma once
// Merging coplanar faces: a surface tessellated into many small triangles (as CAD exports write
// a wall) is triangulated again from its outline, so the bake's cost follows the scene's
// surfaces rather than its exporter (face clusters after Willmott, Heckbert and Garland 1999,
// carried to the end: the cluster becomes the face). CGAL lives in coplanar.cpp alone.
#include <cstdint>
#include <vector>

#include "mesh/contacts.h"

namespace radbake::mesh {

struct CoplanarReport {
    std::size_t regions = 0;    ///< regions triangulated again (three faces or more each)
    std::size_t faces_in = 0;   ///< faces those regions had
    std::size_t faces_out = 0;  ///< faces they have now
};

/// Triangulates each region of `surface` again from its outline: a region is a set of faces
/// joined across edges shared by exactly two of its faces, with one material, normals within
/// 1e-3 radians, and every corner within `tolerance` of one plane. Outline vertices whose
/// boundary runs straight on (within `tolerance`) in every region they bound are dropped, so a
/// tessellated rectangle becomes two triangles; the regions on either side of an outline drop
/// the same vertices, so the surface stays conforming. Only faces with mergeable[f] != 0 take
/// part (a textured face keeps its source triangle); the others, and regions of fewer than three
/// faces, are kept as they are. The new faces keep their region's orientation and material and
/// have source face k_unknown_source_face. Holes and outlines that touch at a vertex are kept.
/// Unused positions are removed. Deterministic. Throws std::invalid_argument unless
/// face_material, source_face and mergeable have one entry per triangle.
CoplanarReport merge_coplanar(ContactSurface& surface, const std::vector<std::uint8_t>& mergeable,
                              double tolerance);

}  // namespace radbake::mesh
