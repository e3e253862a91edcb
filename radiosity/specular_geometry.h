#pragma once
// The mirror and glass surfaces of a scene, and the one Embree scene that every ray of a bake
// and of the Whitted renderer traces: the patches plus those surfaces. Mirror and glass carry or
// block light in both bake methods and both renderers but get no patches.
#include <array>
#include <cstdint>
#include <vector>

#include "mesh/math.h"
#include "mesh/patches.h"
#include "mesh/scene.h"
#include "radiosity/ray_scene.h"

namespace radbake::radiosity {

struct SpecularGeometry {
    std::vector<Point3> positions;  ///< three per triangle, unshared
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<const mesh::Material*> triangle_material;  ///< per triangle, into the scene
    std::vector<SphereShape> spheres;
    std::vector<const mesh::Material*> sphere_material;  ///< per sphere, into the scene

    bool empty() const { return triangles.empty() && spheres.empty(); }
};

/// Every non-diffuse triangle (mesh by mesh, in face order) and sphere of `scene`. The material
/// pointers point into `scene`, which must outlive the result.
SpecularGeometry collect_specular_geometry(const mesh::Scene& scene);

/// Geometry ids of a PatchRayScene: the patches (prim_id = patch index) and the mirror and glass
/// triangles (prim_id = index into SpecularGeometry::triangles); spheres have
/// rays.sphere_geom_id() and prim_id = index into SpecularGeometry::spheres.
inline constexpr std::uint32_t k_patch_geom = 0;
inline constexpr std::uint32_t k_specular_geom = 1;

/// Patches (or any triangles standing for the diffuse surfaces, such as the hierarchical
/// bake's input faces) plus the scene's mirror and glass, in one Embree scene. `scene` must
/// outlive it (material pointers); `patches` only its constructor.
struct PatchRayScene {
    PatchRayScene(const mesh::Scene& scene, const mesh::PatchMesh& patches);

    SpecularGeometry specular;
    RayScene rays;

    /// The material of a mirror or glass hit; nullptr for a patch.
    const mesh::Material* specular_material(const Hit& hit) const;
    /// The hit point computed from the primitive (barycentrics, or the sphere's centre and
    /// normal) rather than origin + t * direction, whose rounding grows with t. `patches` is the
    /// mesh the scene was built from.
    Point3 hit_position(const mesh::PatchMesh& patches, const Hit& hit) const;
};

}  // namespace radbake::radiosity
