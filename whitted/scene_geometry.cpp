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

/// Points of the midpoint rule that averages an emission texture over each emitting triangle.
constexpr int k_emitter_mean_samples = 4096;

bool emits(const mesh::Material& m) {
    return m.type == mesh::MaterialType::diffuse && m.is_emissive();
}

}  // namespace

float uniform_cone_pdf(float cos_theta_max) {
    return 1.0f / (2.0f * k_pi * (1.0f - cos_theta_max));
}

SceneGeometry::SceneGeometry(const mesh::Scene& scene,
                             std::optional<mesh::TextureFilter> texture_filter)
    : m_scene(&scene),
      m_texture_filter(texture_filter),
      m_rays(build_rays(scene)),
      m_sky(scene.sky) {
    std::uint32_t first = 0;
    for (std::size_t mi = 0; mi < scene.meshes.size(); ++mi) {
        const mesh::TriangleMesh& m = scene.meshes[mi];
        m_first_triangle.push_back(first);
        first += static_cast<std::uint32_t>(m.triangles.size());
        for (std::size_t t = 0; t < m.triangles.size(); ++t) {
            const std::uint32_t mat = t < m.face_material.size() ? m.face_material[t] : 0;
            m_triangle_material.push_back(mat);
            std::uint32_t emitter = k_not_emitter;
            if (mat < scene.materials.size() && emits(scene.materials[mat])) {
                Emitter e;
                e.shape = Emitter::Shape::triangle;
                e.p0 = m.positions[m.triangles[t][0]];
                e.p1 = m.positions[m.triangles[t][1]];
                e.p2 = m.positions[m.triangles[t][2]];
                const Vec3 cross = (e.p1 - e.p0).cross(e.p2 - e.p0);
                e.area = 0.5f * cross.norm();
                e.radiance = scene.materials[mat].emission;
                if (const mesh::TextureMap& map = scene.materials[mat].emission_map; map) {
                    e.emission_map = &map;
                    e.uv = m.uvs[t];
                    e.radiance = map.triangle_mean(e.uv, k_emitter_mean_samples);
                }
                if (e.area > 0.0f) {
                    e.normal = cross.normalized();
                    emitter = static_cast<std::uint32_t>(m_emitters.size());
                    m_emitters.push_back(e);
                }
            }
            m_triangle_emitter.push_back(emitter);
        }
    }
    for (const mesh::Sphere& s : scene.spheres) {
        std::uint32_t emitter = k_not_emitter;
        if (s.material < scene.materials.size() && emits(scene.materials[s.material]) &&
            s.radius > 0.0f) {
            Emitter e;
            e.shape = Emitter::Shape::sphere;
            e.center = s.center;
            e.radius = s.radius;
            e.area = 4.0f * k_pi * s.radius * s.radius;
            e.radiance = scene.materials[s.material].emission;
            if (const mesh::TextureMap& map = scene.materials[s.material].emission_map; map) {
                e.emission_map = &map;
            }
            emitter = static_cast<std::uint32_t>(m_emitters.size());
            m_emitters.push_back(e);
        }
        m_sphere_emitter.push_back(emitter);
    }

    // Selection by power: area * luminance(L_e), summed in double in emitter order.
    std::vector<double> power(m_emitters.size());
    for (std::size_t i = 0; i < m_emitters.size(); ++i) {
        power[i] = static_cast<double>(m_emitters[i].area) *
                   std::max(0.0f, luminance(m_emitters[i].radiance));
        m_total_power += power[i];
    }
    if (m_total_power <= 0.0) {
        // Emitters of zero luminance (pure-colour corner cases): select by area instead.
        m_total_power = 0.0;
        for (std::size_t i = 0; i < m_emitters.size(); ++i) {
            power[i] = m_emitters[i].area;
            m_total_power += power[i];
        }
    }
    double running = 0.0;
    for (std::size_t i = 0; i < m_emitters.size(); ++i) {
        running += power[i];
        m_selection_cdf.push_back(static_cast<float>(running / m_total_power));
        m_selection_pdf.push_back(static_cast<float>(power[i] / m_total_power));
    }
    if (!m_selection_cdf.empty()) m_selection_cdf.back() = 1.0f;
}

std::optional<SurfaceHit> SceneGeometry::intersect(const radiosity::Ray& ray) const {
    return surface_hit(ray, m_rays.intersect(ray));
}

std::optional<SurfaceHit> SceneGeometry::surface_hit(const radiosity::Ray& ray,
                                                     const radiosity::Hit& h) const {
    if (!h.valid()) return std::nullopt;
    SurfaceHit s;
    s.hit = h;
    s.t = h.t;
    s.normal = h.normal;
    if (h.geom_id == m_rays.sphere_geom_id()) {
        const mesh::Sphere& sphere = m_scene->spheres[h.prim_id];
        // On the sphere itself rather than o + t d: offsets then start from the true surface.
        s.position = sphere.center + sphere.radius * h.normal;
        s.material = sphere.material;
        s.emitter = m_sphere_emitter[h.prim_id];
    } else {
        const mesh::TriangleMesh& m = m_scene->meshes[h.geom_id];
        const auto& tri = m.triangles[h.prim_id];
        s.position = (1.0f - h.u - h.v) * m.positions[tri[0]] + h.u * m.positions[tri[1]] +
                     h.v * m.positions[tri[2]];
        const std::uint32_t flat = m_first_triangle[h.geom_id] + h.prim_id;
        s.material = m_triangle_material[flat];
        s.emitter = m_triangle_emitter[flat];
    }
    s.front = ray.direction.dot(h.normal) < 0.0f;
    return s;
}

mesh::UvFootprint SceneGeometry::footprint(const SurfaceHit& hit,
                                           const std::optional<OffsetPoints>& offsets) const {
    if (hit.hit.geom_id == m_rays.sphere_geom_id()) {
        return sphere_footprint(m_scene->spheres[hit.hit.prim_id], hit.position, offsets);
    }
    return triangle_footprint(m_scene->meshes[hit.hit.geom_id], hit.hit.prim_id, hit.position,
                              offsets);
}

Rgb SceneGeometry::reflectance(const SurfaceHit& hit, const mesh::UvFootprint& footprint) const {
    const mesh::Material& m = material(hit.material);
    return m.reflectance_map ? m.reflectance_map.value(footprint, m_texture_filter) : m.reflectance;
}

Rgb SceneGeometry::emitted_radiance(const SurfaceHit& hit,
                                    const mesh::UvFootprint& footprint) const {
    const Emitter& e = m_emitters[hit.emitter];
    return e.emission_map ? e.emission_map->value(footprint, m_texture_filter) : e.radiance;
}

std::uint32_t SceneGeometry::select_emitter(float u) const {
    const auto it = std::upper_bound(m_selection_cdf.begin(), m_selection_cdf.end(), u);
    return static_cast<std::uint32_t>(std::min<std::size_t>(
        static_cast<std::size_t>(it - m_selection_cdf.begin()), m_emitters.size() - 1));
}

std::optional<LightSample> SceneGeometry::sample_light(const Point3& reference, float u_select,
                                                       const Vec2& u) const {
    if (m_emitters.empty()) return std::nullopt;
    return sample_emitter(select_emitter(u_select), reference, u);
}

std::optional<LightSample> SceneGeometry::sample_light(const Point3& reference,
                                                       const Vec2& u) const {
    if (m_emitters.empty()) return std::nullopt;
    const std::uint32_t index = select_emitter(u.x());
    const float low = index == 0 ? 0.0f : m_selection_cdf[index - 1];
    const float stretched =
        std::clamp((u.x() - low) / m_selection_pdf[index], 0.0f, 0x1.fffffep-1f);
    return sample_emitter(index, reference, Vec2(stretched, u.y()));
}

std::optional<LightSample> SceneGeometry::sample_emitter(std::uint32_t index,
                                                         const Point3& reference,
                                                         const Vec2& u) const {
    const Emitter& e = m_emitters[index];
    const float select = m_selection_pdf[index];
    LightSample ls;
    ls.emitter = index;
    ls.radiance = e.radiance;
    if (e.shape == Emitter::Shape::triangle) {
        const auto b = sample_triangle(u);
        ls.position = b[0] * e.p0 + b[1] * e.p1 + b[2] * e.p2;
        ls.normal = e.normal;
        if (e.emission_map) {
            mesh::UvFootprint f;
            f.uv = b[0] * e.uv[0] + b[1] * e.uv[1] + b[2] * e.uv[2];
            ls.radiance = e.emission_map->value(f, m_texture_filter);
        }
        const Vec3 d = ls.position - reference;
        const float dist2 = d.squaredNorm();
        if (!(dist2 > 0.0f)) return std::nullopt;
        const float inv_distance = 1.0f / std::sqrt(dist2);
        ls.distance = dist2 * inv_distance;
        ls.direction = d * inv_distance;
        const float cos_light = -ls.direction.dot(e.normal);
        if (cos_light <= 0.0f) return std::nullopt;  // the back side emits nothing
        ls.pdf = select * dist2 / (cos_light * e.area);
        return ls;
    }
    // Sphere: uniform over the cone of directions it subtends (visible cap only).
    const Vec3 to_center = e.center - reference;
    const float dc2 = to_center.squaredNorm();
    const float r2 = e.radius * e.radius;
    if (dc2 <= r2) return std::nullopt;  // inside: the outward emission cannot reach us
    const float dc = std::sqrt(dc2);
    const float sin2_max = r2 / dc2;
    const float cos_max = std::sqrt(std::max(0.0f, 1.0f - sin2_max));
    // 1 - cos_max written without cancellation, for small distant spheres.
    const float one_minus_cos_max = sin2_max / (1.0f + cos_max);
    const float one_minus_cos = u.x() * one_minus_cos_max;
    const float cos_theta = 1.0f - one_minus_cos;
    const float sin2_theta = std::max(0.0f, one_minus_cos * (2.0f - one_minus_cos));
    const float sin_theta = std::sqrt(sin2_theta);
    const float phi = 2.0f * k_pi * u.y();
    const Frame frame = Frame::from_normal(to_center / dc);
    ls.direction = unit_vector(
        frame.to_world(Vec3(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta)));
    // Distance to the near intersection along the direction (pbrt-v3 Sphere::Sample).
    const float half_chord2 = std::max(0.0f, r2 - dc2 * sin2_theta);
    ls.distance = dc * cos_theta - std::sqrt(half_chord2);
    ls.position = reference + ls.distance * ls.direction;
    ls.normal = unit_vector(ls.position - e.center);
    ls.position = e.center + e.radius * ls.normal;
    if (e.emission_map) {
        mesh::UvFootprint f;
        f.uv = mesh::sphere_uv(ls.normal);
        ls.radiance = e.emission_map->value(f, m_texture_filter);
    }
    ls.pdf = select / (2.0f * k_pi * one_minus_cos_max);
    return ls;
}

float SceneGeometry::light_pdf(const Point3& reference, const SurfaceHit& hit) const {
    if (hit.emitter == k_not_emitter || !hit.front) return 0.0f;
    const Emitter& e = m_emitters[hit.emitter];
    const float select = m_selection_pdf[hit.emitter];
    if (e.shape == Emitter::Shape::triangle) {
        const Vec3 d = hit.position - reference;
        const float dist2 = d.squaredNorm();
        const float cos_light = std::fabs(d.dot(e.normal)) / std::sqrt(dist2);
        if (!(cos_light > 0.0f)) return 0.0f;
        return select * dist2 / (cos_light * e.area);
    }
    const float dc2 = (e.center - reference).squaredNorm();
    const float r2 = e.radius * e.radius;
    if (dc2 <= r2) return 0.0f;
    const float sin2_max = r2 / dc2;
    const float cos_max = std::sqrt(std::max(0.0f, 1.0f - sin2_max));
    return select / (2.0f * k_pi * (sin2_max / (1.0f + cos_max)));
}

}  // namespace radbake::whitted
