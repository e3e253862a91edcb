#pragma once
// The mirror and glass surfaces of a scene, gathered for a RayScene: they carry or block the
// light of both bake methods but get no patches.
#include <array>
#include <cstdint>
#include <vector>

#include "mesh/math.h"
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

}  // namespace radbake::radiosity
