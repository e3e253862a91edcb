#pragma once
// Contacts between surfaces, before patching: where a face touches or crosses another face (a
// wall's foot on the floor, a block on the floor, a divider against a back wall, a box pushed into
// a wall), faces are split along the contact lines, and the parts that lie face to face against
// another face or inside another closed solid are hidden. CGAL lives in contacts.cpp alone.
// The method, its tolerance and its limits: docs/radiosity.md, "Contacts and hidden parts".
#include <array>
#include <cstdint>
#include <vector>

#include "mesh/math.h"

namespace radbake::mesh {

/// Relative contact tolerance: distances up to this times the diagonal of the surfaces'
/// bounding box count as touching (1e-5: 100 times single-precision rounding of coordinates,
/// and 1/10 of the Cornell lamp's 0.1 mm gap under the ceiling).
inline constexpr double k_contact_relative_tolerance = 1e-5;

struct ContactOptions {
    bool enabled = true;
    /// Absolute tolerance in scene units; 0: k_contact_relative_tolerance x the diagonal.
    double tolerance = 0;
    /// Near occluders: a triangle lying wholly in front of a face, within this distance (scene
    /// units) of its plane and within 45 degrees of parallel to it, cuts the face along its
    /// outline projected onto it, where its shadow edge falls (a lamp hung just below a
    /// ceiling). The pieces are not hidden. make_patches passes a quarter of its first patch
    /// size; 0: off.
    double near_distance = 0;
    /// Cut triangles get Steiner points this far apart (scene units) on their edges and inside,
    /// so their pieces are well shaped (make_patches passes its first patch size); 0: none.
    double steiner_spacing = 0;
};

/// What contact resolution did, for the bake report.
struct ContactReport {
    bool enabled = false;
    double tolerance = 0;             ///< scene units, as used
    std::size_t candidate_pairs = 0;  ///< triangle pairs whose boxes (grown by the tolerance) meet
    std::size_t contact_pairs = 0;    ///< pairs that touch or cross along a line or an area
    double near_distance = 0;         ///< scene units, as used (0: near occluders off)
    std::size_t near_pairs = 0;       ///< (face, near occluder) pairs whose outline cut the face
    std::size_t faces_split = 0;      ///< input triangles cut into pieces
    std::size_t pieces = 0;           ///< triangles those were cut into
    std::size_t hidden_faces = 0;     ///< triangles (pieces or whole) left out as hidden
    double hidden_area = 0;           ///< their area, scene units squared
    std::size_t coplanar_overlaps = 0;   ///< pieces lying on a face of the same orientation
    double coplanar_overlap_area = 0;    ///< their area (merged: the later face's copy is hidden)
    std::size_t inside_solid_faces = 0;  ///< hidden pieces inside another closed object
};

/// One object's triangles, as make_patches prepares them; resolve_contacts rewrites them.
struct ContactSurface {
    std::uint32_t object = 0;
    std::vector<Point3> positions;
    std::vector<std::array<std::uint32_t, 3>> triangles;  ///< counter-clockwise
    std::vector<std::uint32_t> face_material;             ///< per triangle
    std::vector<std::uint32_t> source_face;               ///< per triangle
    /// Per triangle, bit c: edge (corner c, corner c + 1) lies on a contact line. Filled by
    /// resolve_contacts (may be empty before).
    std::vector<std::uint8_t> contact_edges;
};

/// Finds every pair of triangles (of any surfaces, the same one included) that touch or cross,
/// splits both along the shared line (constrained Delaunay triangulation of each cut triangle in
/// its plane), and removes the pieces that are hidden:
/// - face to face: the piece lies on a face of opposite orientation (a block's bottom and the
///   floor under it, a wall's end against another wall): both pieces go;
/// - coplanar duplicates: the piece lies on a face of the same orientation: the copy in the later
///   surface (or later triangle) goes, the first stays;
/// - inside: the piece lies inside another surface that is closed (every edge shared by an even
///   number of its triangles), by ray parity.
/// Faces are also cut, not hidden, along the projected outlines of near occluders
/// (ContactOptions::near_distance).
/// Winding, materials and source faces are kept; new vertices on an edge shared by two
/// triangles of a surface are the same vertex in both, so surfaces stay conforming.
/// Deterministic for any thread count.
ContactReport resolve_contacts(std::vector<ContactSurface>& surfaces,
                               const ContactOptions& options = {});

}  // namespace radbake::mesh
