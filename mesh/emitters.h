#pragma once
// The scene's emitters as lights: every emitting diffuse triangle and sphere with its radiance,
// the power table and the light tree (mesh/light_tree.h) that select among them, and area
// (triangles) or solid-angle (spheres) sampling with its density. Both renderers sample light
// through this one list.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "mesh/light_tree.h"
#include "mesh/math.h"
#include "mesh/sampling.h"
#include "mesh/scene.h"
#include "mesh/texture.h"

namespace radbake::mesh {

inline constexpr std::uint32_t k_not_emitter = 0xffffffffu;

/// A point on a triangle light seen from `reference`, before the checks that may reject it.
struct TrianglePoint {
    Point3 position;
    Vec3 direction;  ///< unit, from the reference point to `position`
    float distance, pdf;
    bool valid;  ///< false when `reference` is on the back side or on the triangle itself
};

/// The point at barycentrics `b` (sample_triangle's) on the triangle (p0, p1, p2) of unit front
/// normal `normal` and area `area`, with its solid-angle density from `reference` times
/// `select`. Every value is computed whether or not the point is valid, without branches, so
/// that loops over many light samples vectorise (the path tracer's diffuse bounces).
inline TrianglePoint triangle_light_point(const Point3& p0, const Point3& p1, const Point3& p2,
                                          const Vec3& normal, float area, float select,
                                          const Point3& reference, const std::array<float, 3>& b) {
    TrianglePoint t;
    t.position = b[0] * p0 + b[1] * p1 + b[2] * p2;
    const Vec3 d = t.position - reference;
    const float dist2 = d.squaredNorm();
    const float inv_distance = 1.0f / std::sqrt(dist2);
    t.distance = dist2 * inv_distance;
    t.direction = d * inv_distance;
    const float cos_light = -t.direction.dot(normal);
    t.pdf = select * dist2 / (cos_light * area);
    t.valid = (dist2 > 0.0f) & (cos_light > 0.0f);  // the back side emits nothing
    return t;
}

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
    const TextureMap* emission_map = nullptr;  ///< into Scene::materials; null: constant
    std::array<Vec2, 3> uv{Vec2::Zero(), Vec2::Zero(), Vec2::Zero()};  ///< triangle corners
};

/// A point chosen on an emitter, seen from a reference point.
struct LightSample {
    Point3 position = Point3::Zero();
    Vec3 normal = Vec3::Zero();     ///< unit, the emitting side
    Vec3 direction = Vec3::Zero();  ///< unit, from the reference point to `position`
    float distance = 0.0f;
    Rgb radiance = Rgb::Zero();  ///< L_e arriving along -direction
    float pdf = 0.0f;            ///< solid-angle density at the reference point, selection included
    std::uint32_t emitter = k_not_emitter;
};

/// The emitters of a scene with their selection table. The scene must outlive it (texture
/// pointers). Queries are const and thread-safe; `filter`, when given, replaces each emission
/// texture's own filter for the lookup.
class EmitterSet {
public:
    EmitterSet() = default;
    explicit EmitterSet(const Scene& scene);

    std::span<const Emitter> emitters() const { return m_emitters; }
    bool empty() const { return m_emitters.empty(); }
    /// The emitter of triangle `triangle` of mesh `mesh_index`, or k_not_emitter.
    std::uint32_t triangle_emitter(std::size_t mesh_index, std::size_t triangle) const {
        return m_triangle_emitter[m_first_triangle[mesh_index] + triangle];
    }
    /// The emitter of sphere `sphere`, or k_not_emitter.
    std::uint32_t sphere_emitter(std::size_t sphere) const { return m_sphere_emitter[sphere]; }

    /// Sum over emitters of area * luminance(L_e) (L_e the emitter's mean radiance): the weight of
    /// light selection, so textured emitters are chosen in proportion to their power. Emitters
    /// of zero luminance (pure-colour corner cases) are selected by area instead.
    double total_power() const { return m_total_power; }
    /// Probability that sample() picks emitter i.
    float selection_probability(std::uint32_t emitter) const { return m_selection_pdf[emitter]; }

    /// Picks an emitter by power with `u_select`, then a point on it with `u`: uniform by area
    /// on triangles, uniform over the visible cone on spheres (Shirley and Wang 1996). Empty when
    /// there is no emitter or `reference` cannot receive light from the chosen one.
    std::optional<LightSample> sample(const Point3& reference, float u_select, const Vec2& u,
                                      std::optional<TextureFilter> filter = std::nullopt) const;
    /// As above with one pair: u.x() picks the emitter and is then stretched back to [0, 1)
    /// within the chosen emitter's share, so a stratified pair stays stratified on each light.
    std::optional<LightSample> sample(const Point3& reference, const Vec2& u,
                                      std::optional<TextureFilter> filter = std::nullopt) const {
        if (m_emitters.empty()) return std::nullopt;
        const CdfPick pick = pick_in_cdf(m_selection_cdf, m_selection_pdf, u.x());
        const auto index = static_cast<std::uint32_t>(pick.index);
        return sample_emitter(index, m_selection_pdf[index], reference, Vec2(pick.u, u.y()),
                              filter);
    }
    /// A point on emitter `index` from `u`, as sample() chooses it once it has picked that
    /// emitter, for callers that select emitters their own way: the pdf is `selection` (the
    /// caller's probability of picking it) times the point's density on the emitter.
    std::optional<LightSample> sample_on(std::uint32_t index, float selection,
                                         const Point3& reference, const Vec2& u,
                                         std::optional<TextureFilter> filter = std::nullopt) const {
        return sample_emitter(index, selection, reference, u, filter);
    }
    /// Solid-angle density with which sample(), called at `reference`, returns the point
    /// `position` on the emitting side of emitter `emitter` (selection included).
    float pdf(const Point3& reference, std::uint32_t emitter, const Point3& position) const {
        return point_pdf(reference, emitter, position, m_selection_pdf[emitter]);
    }

    /// As sample(reference, u), with the emitter chosen for a receiver at `reference` whose
    /// normal `normal` points to the side that receives (mesh/light_tree.h): by power over
    /// distance and by the angles at which the light can arrive, so that a room's samples go
    /// to its own lamps. Empty where no emitter can light that side.
    std::optional<LightSample> sample(const Point3& reference, const Vec3& normal, const Vec2& u,
                                      std::optional<TextureFilter> filter = std::nullopt) const {
        const std::optional<LightChoice> choice = choose(reference, normal, u.x());
        if (!choice) return std::nullopt;
        return sample_emitter(choice->emitter, choice->probability, reference,
                              Vec2(choice->u, u.y()), filter);
    }
    /// The first step of sample(reference, normal, u): the emitter, its probability and u.x()
    /// stretched within it (the point then comes from sample_on with (choice.u, u.y())).
    std::optional<LightChoice> choose(const Point3& reference, const Vec3& normal,
                                      float u_select) const {
        return m_tree.choose(reference, normal, u_select);
    }
    /// The light tree choose() asks.
    const LightTree& tree() const { return m_tree; }
    /// Solid-angle density with which sample(reference, normal, .) returns the point `position`
    /// of emitter `emitter` (selection included).
    float pdf(const Point3& reference, const Vec3& normal, std::uint32_t emitter,
              const Point3& position) const {
        const float select = m_tree.probability(reference, normal, emitter);
        return select > 0.0f ? point_pdf(reference, emitter, position, select) : 0.0f;
    }

private:
    /// The density of `position` on emitter `emitter` seen from `reference`, times `select`.
    float point_pdf(const Point3& reference, std::uint32_t emitter, const Point3& position,
                    float select) const;
    /// Inline for the common case, a triangle of constant radiance: every light sample of
    /// every bounce comes here.
    std::optional<LightSample> sample_emitter(std::uint32_t index, float select,
                                              const Point3& reference, const Vec2& u,
                                              std::optional<TextureFilter> filter) const {
        const Emitter& e = m_emitters[index];
        if (e.shape != Emitter::Shape::triangle || e.emission_map) {
            return sample_textured_or_sphere(index, select, reference, u, filter);
        }
        std::optional<LightSample> ls =
            sample_triangle_emitter(e, select, reference, sample_triangle(u));
        if (ls) ls->emitter = index;
        return ls;
    }
    /// The point, normal, direction and pdf of a triangle emitter's sample at barycentrics `b`
    /// (sample_triangle's), with its mean radiance; empty when `reference` is on the back side
    /// or on the emitter itself.
    static std::optional<LightSample> sample_triangle_emitter(const Emitter& e, float select,
                                                              const Point3& reference,
                                                              const std::array<float, 3>& b) {
        const TrianglePoint t =
            triangle_light_point(e.p0, e.p1, e.p2, e.normal, e.area, select, reference, b);
        if (!t.valid) return std::nullopt;
        LightSample ls;
        ls.radiance = e.radiance;
        ls.position = t.position;
        ls.normal = e.normal;
        ls.distance = t.distance;
        ls.direction = t.direction;
        ls.pdf = t.pdf;
        return ls;
    }
    std::optional<LightSample> sample_textured_or_sphere(std::uint32_t index, float select,
                                                         const Point3& reference, const Vec2& u,
                                                         std::optional<TextureFilter> filter) const;

    std::vector<Emitter> m_emitters;
    /// Flattened per-triangle emitter index: m_first_triangle[mesh] + triangle.
    std::vector<std::uint32_t> m_first_triangle;
    std::vector<std::uint32_t> m_triangle_emitter;
    std::vector<std::uint32_t> m_sphere_emitter;
    std::vector<float> m_selection_cdf;  ///< inclusive, last entry 1
    std::vector<float> m_selection_pdf;
    LightTree m_tree;  ///< the same weights as the power table, over the emitters' bounds
    double m_total_power = 0.0;
};

/// Solid-angle density of a direction chosen uniformly in the cone of half-angle theta_max
/// (cos_theta_max < 1): 1 / (2 pi (1 - cos_theta_max)).
float uniform_cone_pdf(float cos_theta_max);

}  // namespace radbake::mesh
