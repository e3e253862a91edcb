#pragma once
// Patches: the diffuse surfaces of a scene cut into well-shaped triangles, the unknowns of the
// radiosity system. Each patch has two sides (front = its geometric normal's side) and keeps one
// radiosity per side (docs/design.md).
#include <array>
#include <cstdint>
#include <vector>

#include "mesh/math.h"
#include "mesh/progress.h"
#include "mesh/scene.h"

namespace radbake::mesh {

struct PatchOptions {
    float max_edge = 0.0f;         ///< longest patch edge in scene units; 0: use target_count
    std::size_t target_count = 0;  ///< about this many patches in all, spread by area; 0: default
    bool remesh = false;           ///< CGAL isotropic remeshing to the patch size first
};

struct Patch {
    std::array<std::uint32_t, 3> vertices;  ///< into PatchMesh::positions, counter-clockwise
    std::uint32_t object;       ///< Scene::meshes index, or meshes.size() + sphere index
    std::uint32_t source_face;  ///< triangle of that mesh (for spheres: tessellation face)
    std::uint32_t material;     ///< Scene::materials index
    float area;                 ///< scene units squared
    Point3 centroid;
    Vec3 normal;       ///< unit, front side
    Rgb reflectance;   ///< rho, both sides
    Rgb emittance;     ///< E = pi L_e (W/m^2), front side only
};

/// What input repair did (CGAL Polygon Mesh Processing), for the bake report.
struct RepairReport {
    std::size_t degenerate_faces_removed = 0;
    std::size_t duplicate_vertices_merged = 0;
    std::size_t self_intersections = 0;  ///< pairs of faces, reported, not fixed
    std::size_t remeshed_objects = 0;
};

struct PatchMesh {
    std::vector<Point3> positions;
    std::vector<Patch> patches;
    RepairReport repair;

    double total_area() const;
};

/// Cuts every diffuse surface of `scene` into patches (mirror and dielectric surfaces get none).
/// Throws InputError on bad options (negative size).
PatchMesh make_patches(const Scene& scene, const PatchOptions& options,
                       const ProgressFn& progress = {});

}  // namespace radbake::mesh
