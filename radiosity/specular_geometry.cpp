#include "radiosity/specular_geometry.h"

namespace radbake::radiosity {
namespace {

RayScene build_rays(const SpecularGeometry& specular, const mesh::PatchMesh& patches) {
    std::vector<std::array<std::uint32_t, 3>> patch_triangles;
    patch_triangles.reserve(patches.patches.size());
    for (const mesh::Patch& p : patches.patches) patch_triangles.push_back(p.vertices);
    const std::array<TriangleSet, 2> sets{TriangleSet{patches.positions, patch_triangles},
                                          TriangleSet{specular.positions, specular.triangles}};
    return RayScene(sets, specular.spheres);
}

Point3 interpolate(std::span<const Point3> positions, const std::array<std::uint32_t, 3>& tri,
                   const Hit& hit) {
    return (1.0f - hit.u - hit.v) * positions[tri[0]] + hit.u * positions[tri[1]] +
           hit.v * positions[tri[2]];
}

}  // namespace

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

PatchRayScene::PatchRayScene(const mesh::Scene& scene, const mesh::PatchMesh& patches)
    : specular(collect_specular_geometry(scene)), rays(build_rays(specular, patches)) {}

const mesh::Material* PatchRayScene::specular_material(const Hit& hit) const {
    if (hit.geom_id == k_specular_geom) return specular.triangle_material[hit.prim_id];
    if (hit.geom_id == rays.sphere_geom_id()) return specular.sphere_material[hit.prim_id];
    return nullptr;
}

Point3 PatchRayScene::hit_position(const mesh::PatchMesh& patches, const Hit& hit) const {
    if (hit.geom_id == k_patch_geom) {
        return interpolate(patches.positions, patches.patches[hit.prim_id].vertices, hit);
    }
    if (hit.geom_id == k_specular_geom) {
        return interpolate(specular.positions, specular.triangles[hit.prim_id], hit);
    }
    const SphereShape& sphere = specular.spheres[hit.prim_id];
    return sphere.center + sphere.radius * hit.normal;
}

}  // namespace radbake::radiosity
