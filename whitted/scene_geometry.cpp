#include "whitted/scene_geometry.h"

#include <algorithm>
#include <cmath>

#include "mesh/sampling.h"

namespace radbake::whitted {
namespace {

radiosity::RayScene build_rays(const mesh::Scene& scene) {
    std::vector<radiosity::TriangleSet> meshes;
    meshes.reserve(scene.meshes.size());
    for (const mesh::TriangleMesh& m : scene.meshes) meshes.push_back({m.positions, m.triangles});
    std::vector<radiosity::SphereShape> spheres;
    spheres.reserve(scene.spheres.size());
    for (const mesh::Sphere& s : scene.spheres) spheres.push_back({s.center, s.radius});
    return radiosity::RayScene(meshes, spheres);
}

}  // namespace

SceneGeometry::SceneGeometry(const mesh::Scene& scene,
                             std::optional<mesh::TextureFilter> texture_filter)
    : m_scene(&scene),
      m_texture_filter(texture_filter),
      m_rays(build_rays(scene)),
      m_sphere_geom_id(m_rays.sphere_geom_id()),
      m_lights(scene),
      m_sky(scene.sky) {}

std::optional<SurfaceHit> SceneGeometry::intersect(const radiosity::Ray& ray) const {
    return surface_hit(ray, m_rays.intersect(ray));
}

mesh::UvFootprint SceneGeometry::footprint(const SurfaceHit& hit,
                                           const std::optional<OffsetPoints>& offsets) const {
    if (hit.hit.geom_id == m_rays.sphere_geom_id()) {
        return sphere_footprint(m_scene->spheres[hit.hit.prim_id], hit.position, offsets);
    }
    return triangle_footprint(m_scene->meshes[hit.hit.geom_id], hit.hit.prim_id, hit.position,
                              offsets);
}

Rgb SceneGeometry::emitted_radiance(const SurfaceHit& hit,
                                    const mesh::UvFootprint& footprint) const {
    const Emitter& e = m_lights.emitters()[hit.emitter];
    return e.emission_map ? e.emission_map->value(footprint, m_texture_filter) : e.radiance;
}

}  // namespace radbake::whitted
