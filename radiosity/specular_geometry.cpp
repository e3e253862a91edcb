#include "radiosity/specular_geometry.h"

namespace radbake::radiosity {

SpecularGeometry collect_specular_geometry(const mesh::Scene& scene) {
    SpecularGeometry g;
    for (const mesh::TriangleMesh& m : scene.meshes) {
        for (std::size_t t = 0; t < m.triangles.size(); ++t) {
            const mesh::Material& mat = scene.materials.at(m.face_material.at(t));
            if (mat.type == mesh::MaterialType::diffuse) continue;
            const auto base = static_cast<std::uint32_t>(g.positions.size());
            for (int k = 0; k < 3; ++k) g.positions.push_back(m.positions[m.triangles[t][k]]);
            g.triangles.push_back({base, base + 1, base + 2});
            g.triangle_material.push_back(&mat);
        }
    }
    for (const mesh::Sphere& s : scene.spheres) {
        const mesh::Material& mat = scene.materials.at(s.material);
        if (mat.type == mesh::MaterialType::diffuse) continue;  // tessellated into patches
        g.spheres.push_back({s.center, s.radius});
        g.sphere_material.push_back(&mat);
    }
    return g;
}

}  // namespace radbake::radiosity
