#pragma once
// The scene as the renderers see it: Embree geometry built once from a frozen mesh::Scene, the
// material and shading point at a hit, and the emitters with light sampling.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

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

inline constexpr std::uint32_t k_not_emitter = 0xffffffffu;

/// An emitting triangle (front side) or sphere (outward): constant radiance L_e, or L_e(u, v)
/// from the material's emission texture.
struct Emitter {
    enum class Shape { triangle, sphere } shape = Shape::triangle;
    /// Triangle corners (counter-clockwise from the front).
    Point3 p0 = Point3::Zero(), p1 = Point3::Zero(), p2 = Point3::Zero();
    Point3 center = Point3::Zero();  ///< sphere
    float radius = 0.0f;
    Vec3 normal = Vec3::Zero();  ///< triangle: unit front normal
    float area = 0.0f;           ///< scene units squared
    /// L_e (W sr^-1 m^-2); for a textured emitter its area-weighted mean over the triangle
    /// (the texture's plain mean on a sphere), which sets the emitter's share of the power.
    Rgb radiance = Rgb::Zero();
    const mesh::TextureMap* emission_map = nullptr;  ///< into Scene::materials; null: constant
    std::array<Vec2, 3> uv{Vec2::Zero(), Vec2::Zero(), Vec2::Zero()};  ///< triangle corners
};

/// A point chosen on an emitter, seen from a reference point.
struct LightSample {
    Point3 position = Point3::Zero();
    Vec3 normal = Vec3::Zero();     ///< unit, the emitting side
    Vec3 direction = Vec3::Zero();  ///< unit, from the reference point to `position`
    float distance = 0.0f;
    Rgb radiance = Rgb::Zero();  ///< L_e arriving along -direction (zero if the back side is seen)
    float pdf = 0.0f;            ///< solid-angle density at the reference point, selection included
    std::uint32_t emitter = k_not_emitter;
};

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
    /// rays()); empty when the ray hit nothing.
    std::optional<SurfaceHit> surface_hit(const radiosity::Ray& ray,
                                          const radiosity::Hit& hit) const;
    bool occluded(const radiosity::Ray& ray) const { return m_rays.occluded(ray); }

    std::optional<mesh::TextureFilter> texture_filter() const { return m_texture_filter; }
    /// Texture coordinates and footprint at a hit (zero footprint without offset points).
    /// Precondition: the hit's material is textured.
    mesh::UvFootprint footprint(const SurfaceHit& hit,
                                const std::optional<OffsetPoints>& offsets) const;
    /// rho at a hit: the reflectance map's value, or the material's constant.
    Rgb reflectance(const SurfaceHit& hit, const mesh::UvFootprint& footprint) const;
    /// L_e at a hit on an emitter's emitting side (footprint as for reflectance).
    Rgb emitted_radiance(const SurfaceHit& hit, const mesh::UvFootprint& footprint) const;

    std::span<const Emitter> emitters() const { return m_emitters; }
    /// The scene's sky (possibly none) with its sampling tables.
    const SkyLight& sky() const { return m_sky; }
    /// Sum over emitters of area * luminance(L_e) (L_e the emitter's mean radiance): the weight of
    /// light selection, so textured emitters are chosen in proportion to their power.
    double total_emitter_power() const { return m_total_power; }
    /// Probability that sample_light picks emitter i (proportional to area * luminance(L_e)).
    float selection_probability(std::uint32_t emitter) const { return m_selection_pdf[emitter]; }

    /// Picks an emitter by power with `u_select`, then a point on it with `u`: uniform by area
    /// on triangles, uniform over the visible cone on spheres (Shirley and Wang 1996). Empty when
    /// the scene has no emitter or the point cannot receive light from the chosen one.
    std::optional<LightSample> sample_light(const Point3& reference, float u_select,
                                            const Vec2& u) const;
    /// As above with one pair: u.x() picks the emitter and is then stretched back to [0, 1)
    /// within the chosen emitter's share, so a stratified pair stays stratified on each light.
    std::optional<LightSample> sample_light(const Point3& reference, const Vec2& u) const;
    /// Solid-angle density with which sample_light, called at `reference`, returns the point
    /// `hit` on an emitter (selection included); zero for non-emitters and back sides.
    float light_pdf(const Point3& reference, const SurfaceHit& hit) const;

private:
    std::uint32_t select_emitter(float u) const;
    std::optional<LightSample> sample_emitter(std::uint32_t index, const Point3& reference,
                                              const Vec2& u) const;

    const mesh::Scene* m_scene;
    std::optional<mesh::TextureFilter> m_texture_filter;
    radiosity::RayScene m_rays;
    /// Flattened per-triangle data: m_first_triangle[mesh] + prim_id indexes both arrays.
    std::vector<std::uint32_t> m_first_triangle;
    std::vector<std::uint32_t> m_triangle_material;
    std::vector<std::uint32_t> m_triangle_emitter;
    std::vector<std::uint32_t> m_sphere_emitter;
    std::vector<Emitter> m_emitters;
    std::vector<float> m_selection_cdf;  ///< inclusive, last entry 1
    std::vector<float> m_selection_pdf;
    double m_total_power = 0.0;
    SkyLight m_sky;
};

/// Solid-angle density of a direction chosen uniformly in the cone of half-angle theta_max
/// (cos_theta_max < 1): 1 / (2 pi (1 - cos_theta_max)).
float uniform_cone_pdf(float cos_theta_max);

}  // namespace radbake::whitted
