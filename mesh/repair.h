#pragma once
// Input mesh repair with CGAL Polygon Mesh Processing, behind a CGAL-free header (CGAL lives in
// repair.cpp alone: it is slow to compile).
#include <cstdint>
#include <vector>

#include "mesh/patches.h"
#include "mesh/scene.h"

namespace radbake::mesh {

struct RepairOptions {
    bool remesh = false;    ///< isotropic remeshing (CGAL) to target_edge after the repair
    float target_edge = 1;  ///< remeshing edge length, scene units
    int remesh_iterations = 3;
};

struct RepairedMesh {
    TriangleMesh mesh;  ///< same name; positions, triangles and face_material after repair
    /// Per output triangle: the input triangle it came from, or k_unknown_source_face after
    /// remeshing (remeshed triangles keep their material, not their source).
    std::vector<std::uint32_t> source_face;
    RepairReport report;
};

/// Merges duplicate vertices (exactly equal positions), removes degenerate faces (repeated or
/// collinear corners, decided with exact predicates), counts self-intersecting face pairs, and
/// with options.remesh runs isotropic remeshing that keeps boundaries, material boundaries and
/// sharp edges (dihedral angle over 30 degrees) in place. Winding, so front sides, is kept.
/// A mesh that is not manifold after the repair is counted but not remeshed.
RepairedMesh repair_mesh(const TriangleMesh& input, const RepairOptions& options = {});

}  // namespace radbake::mesh
