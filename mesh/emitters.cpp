#include "mesh/emitters.h"

#include <algorithm>
#include <cmath>

#include "mesh/sampling.h"

namespace radbake::mesh {
namespace {

/// Points of the midpoint rule that averages an emission texture over each emitting triangle.
constexpr int k_emitter_mean_samples = 4096;

bool emits(const Material& m) { return m.type == MaterialType::diffuse && m.is_emissive(); }

/// 1 - cos(theta_max) of the cone a sphere of squared radius r2 subtends at squared distance
/// dc2 > r2, written without cancellation for small distant spheres.
float one_minus_cos_max(float r2, float dc2) {
    const float sin2_max = r2 / dc2;
    const float cos_max = std::sqrt(std::max(0.0f, 1.0f - sin2_max));
    return sin2_max / (1.0f + cos_max);
}

}  // namespace

float uniform_cone_pdf(float cos_theta_max) {
    return 1.0f / (2.0f * k_pi * (1.0f - cos_theta_max));
}

EmitterSet::EmitterSet(const Scene& scene) {
    std::uint32_t first = 0;
    for (const TriangleMesh& m : scene.meshes) {
        m_first_triangle.push_back(first);
        first += static_cast<std::uint32_t>(m.triangles.size());
        for (std::size_t t = 0; t < m.triangles.size(); ++t) {
            const std::uint32_t mat = t < m.face_material.size() ? m.face_material[t] : 0;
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
                if (const TextureMap& map = scene.materials[mat].emission_map; map) {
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
    for (const Sphere& s : scene.spheres) {
        std::uint32_t emitter = k_not_emitter;
        if (s.material < scene.materials.size() && emits(scene.materials[s.material]) &&
            s.radius > 0.0f) {
            Emitter e;
            e.shape = Emitter::Shape::sphere;
            e.center = s.center;
            e.radius = s.radius;
            e.area = 4.0f * k_pi * s.radius * s.radius;
            e.radiance = scene.materials[s.material].emission;
            if (const TextureMap& map = scene.materials[s.material].emission_map; map) {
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
    m_tree = LightTree(m_emitters, power);
}

std::optional<LightSample> EmitterSet::sample(const Point3& reference, float u_select,
                                              const Vec2& u,
                                              std::optional<TextureFilter> filter) const {
    if (m_emitters.empty()) return std::nullopt;
    const auto index =
        static_cast<std::uint32_t>(pick_in_cdf(m_selection_cdf, m_selection_pdf, u_select).index);
    return sample_emitter(index, m_selection_pdf[index], reference, u, filter);
}

std::optional<LightSample> EmitterSet::sample_textured_or_sphere(
    std::uint32_t index, float select, const Point3& reference, const Vec2& u,
    std::optional<TextureFilter> filter) const {
    const Emitter& e = m_emitters[index];
    if (e.shape == Emitter::Shape::triangle) {
        const auto b = sample_triangle(u);
        std::optional<LightSample> ls = sample_triangle_emitter(e, select, reference, b);
        if (ls) {
            ls->emitter = index;
            UvFootprint f;
            f.uv = b[0] * e.uv[0] + b[1] * e.uv[1] + b[2] * e.uv[2];
            ls->radiance = e.emission_map->value(f, filter);
        }
        return ls;
    }
    LightSample ls;
    ls.emitter = index;
    ls.radiance = e.radiance;
    // Sphere: uniform over the cone of directions it subtends (visible cap only).
    const Vec3 to_center = e.center - reference;
    const float dc2 = to_center.squaredNorm();
    const float r2 = e.radius * e.radius;
    if (dc2 <= r2) return std::nullopt;  // inside: the outward emission cannot reach us
    const float dc = std::sqrt(dc2);
    const float cap = one_minus_cos_max(r2, dc2);
    const float one_minus_cos = u.x() * cap;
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
        UvFootprint f;
        f.uv = sphere_uv(ls.normal);
        ls.radiance = e.emission_map->value(f, filter);
    }
    ls.pdf = select / (2.0f * k_pi * cap);
    return ls;
}

float EmitterSet::point_pdf(const Point3& reference, std::uint32_t emitter, const Point3& position,
                            float select) const {
    const Emitter& e = m_emitters[emitter];
    if (e.shape == Emitter::Shape::triangle) {
        const Vec3 d = position - reference;
        const float dist2 = d.squaredNorm();
        const float cos_light = std::fabs(d.dot(e.normal)) / std::sqrt(dist2);
        if (!(cos_light > 0.0f)) return 0.0f;
        return select * dist2 / (cos_light * e.area);
    }
    const float dc2 = (e.center - reference).squaredNorm();
    const float r2 = e.radius * e.radius;
    if (dc2 <= r2) return 0.0f;
    return select / (2.0f * k_pi * one_minus_cos_max(r2, dc2));
}

}  // namespace radbake::mesh
