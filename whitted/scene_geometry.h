#pragma once
// The scene as the path tracer sees it: Embree geometry built once from a frozen mesh::Scene, the
// material and shading point at a hit, and the scene's emitters (mesh/emitters.h) and sky.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "mesh/emitters.h"
#include "mesh/math.h"
#include "mesh/scene.h"
#include "radiosity/ray_scene.h"
#include "whitted/ray_differential.h"
#include "whitted/sky_light.h"

namespace radbake::whitted {

/// Where a ray met a surface.
struct SurfaceHit {
    Point3 position = Point3::Zero();
    /// Unit geometric normal on the front side ((v1-v0) x (v2-v0); outward for spheres).
    Vec3 normal = Vec3::Zero();
    /// True when the ray arrived on the front side (direction . normal < 0).
    bool front = true;
    float t = 0.0f;
    std::uint32_t material = 0;  ///< index into Scene::materials
    /// Index into SceneGeometry::emitters(), or k_not_emitter when the surface emits nothing.
    std::uint32_t emitter = 0;
    radiosity::Hit hit;  ///< Embree's record: geom_id = mesh index (or spheres), prim_id, (u, v)
};

using mesh::Emitter;
using mesh::k_not_emitter;
using mesh::LightSample;

/// Embree scene plus shading data of a mesh::Scene. The scene must outlive this object; it is
/// read, never changed. All queries are const and thread-safe.
class SceneGeometry {
public:
    /// `texture_filter`, when given, replaces every texture map's own filter (--texture-filter),
    /// for every lookup the renderers make through this geometry.
    explicit SceneGeometry(const mesh::Scene& scene,
                           std::optional<mesh::TextureFilter> texture_filter = std::nullopt);

    const mesh::Scene& scene() const { return *m_scene; }
    const radiosity::RayScene& rays() const { return m_rays; }
    const mesh::Material& material(std::uint32_t index) const { return m_scene->materials[index]; }

    /// Closest surface along the ray, with its shading point.
    std::optional<SurfaceHit> intersect(const radiosity::Ray& ray) const;
    /// The shading point of `hit`, which m_rays returned for `ray` (for batched queries through
    /// rays()); empty when the ray hit nothing. Inline: the path tracer asks it for every hit.
    std::optional<SurfaceHit> surface_hit(const radiosity::Ray& ray,
                                          const radiosity::Hit& h) const {
        if (!h.valid()) return std::nullopt;
        SurfaceHit s;
        s.hit = h;
        s.t = h.t;
        s.normal = h.normal;
        if (h.geom_id == m_sphere_geom_id) {
            const mesh::Sphere& sphere = m_scene->spheres[h.prim_id];
            // On the sphere itself rather than o + t d: offsets then start from the true surface.
            s.position = sphere.center + sphere.radius * h.normal;
            s.material = sphere.material;
            s.emitter = m_lights.sphere_emitter(h.prim_id);
        } else {
            const mesh::TriangleMesh& m = m_scene->meshes[h.geom_id];
            const auto& tri = m.triangles[h.prim_id];
            s.position = (1.0f - h.u - h.v) * m.positions[tri[0]] + h.u * m.positions[tri[1]] +
                         h.v * m.positions[tri[2]];
            s.material = h.prim_id < m.face_material.size() ? m.face_material[h.prim_id] : 0;
            s.emitter = m_lights.triangle_emitter(h.geom_id, h.prim_id);
        }
        s.front = ray.direction.dot(h.normal) < 0.0f;
        return s;
    }
    bool occluded(const radiosity::Ray& ray) const { return m_rays.occluded(ray); }

    std::optional<mesh::TextureFilter> texture_filter() const { return m_texture_filter; }
    /// Texture coordinates and footprint at a hit (zero footprint without offset points).
    /// Precondition: the hit's material is textured.
    mesh::UvFootprint footprint(const SurfaceHit& hit,
                                const std::optional<OffsetPoints>& offsets) const;
    /// rho at a hit: the reflectance map's value, or the material's constant.
    Rgb reflectance(const SurfaceHit& hit, const mesh::UvFootprint& footprint) const {
        const mesh::Material& m = material(hit.material);
        return m.reflectance_map ? m.reflectance_map.value(footprint, m_texture_filter)
                                 : m.reflectance;
    }
    /// L_e at a hit on an emitter's emitting side (footprint as for reflectance).
    Rgb emitted_radiance(const SurfaceHit& hit, const mesh::UvFootprint& footprint) const;

    /// The scene's lights (mesh/emitters.h); the queries below sample them with this geometry's
    /// texture filter.
    const mesh::EmitterSet& lights() const { return m_lights; }
    std::span<const Emitter> emitters() const { return m_lights.emitters(); }
    /// The scene's sky (possibly none) with its sampling tables.
    const SkyLight& sky() const { return m_sky; }
    double total_emitter_power() const { return m_lights.total_power(); }
    float selection_probability(std::uint32_t emitter) const {
        return m_lights.selection_probability(emitter);
    }
    /// mesh::EmitterSet::sample, with this geometry's texture filter.
    std::optional<LightSample> sample_light(const Point3& reference, float u_select,
                                            const Vec2& u) const {
        return m_lights.sample(reference, u_select, u, m_texture_filter);
    }
    std::optional<LightSample> sample_light(const Point3& reference, const Vec2& u) const {
        return m_lights.sample(reference, u, m_texture_filter);
    }
    /// mesh::EmitterSet::sample for a receiver of normal `normal` (the side that receives),
    /// with the emitter chosen by the light tree.
    std::optional<LightSample> sample_light(const Point3& reference, const Vec3& normal,
                                            const Vec2& u) const {
        return m_lights.sample(reference, normal, u, m_texture_filter);
    }
    /// Solid-angle density with which sample_light, called at `reference`, returns the point
    /// `hit` on an emitter (selection included); zero for non-emitters and back sides.
    float light_pdf(const Point3& reference, const SurfaceHit& hit) const {
        if (hit.emitter == k_not_emitter || !hit.front) return 0.0f;
        return m_lights.pdf(reference, hit.emitter, hit.position);
    }
    /// The same for sample_light(reference, normal, u).
    float light_pdf(const Point3& reference, const Vec3& normal, const SurfaceHit& hit) const {
        if (hit.emitter == k_not_emitter || !hit.front) return 0.0f;
        return m_lights.pdf(reference, normal, hit.emitter, hit.position);
    }

private:
    const mesh::Scene* m_scene;
    std::optional<mesh::TextureFilter> m_texture_filter;
    radiosity::RayScene m_rays;
    std::uint32_t m_sphere_geom_id;  ///< m_rays.sphere_geom_id(), kept for surface_hit
    mesh::EmitterSet m_lights;
    SkyLight m_sky;
};

using mesh::uniform_cone_pdf;

}  // namespace radbake::whitted
