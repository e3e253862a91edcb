#include "radiosity/final_gather.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <numbers>
#include <optional>
#include <string>

#include "mesh/emitters.h"
#include "mesh/errors.h"
#include "mesh/random.h"
#include "mesh/sampling.h"
#include "radiosity/ray_scene.h"
#include "radiosity/specular_geometry.h"

namespace radbake::radiosity {
namespace {

constexpr std::uint64_t k_stream_gather_light = 21;
constexpr std::uint64_t k_stream_gather_rays = 22;
constexpr float k_inv_pi = std::numbers::inv_pi_v<float>;
/// How far into its patches a vertex is gathered, as a fraction of the way to their centroids.
constexpr float k_inset = 0.01f;
/// cos 45 degrees: a surface within 45 degrees of facing a vertex, nearer than the vertex's
/// reach, is a near occluder (as mesh/contacts.h cuts faces along).
constexpr float k_facing = 0.7071f;
/// A vertex on a near occluder's outline is gathered this many times the occluder's gap away
/// from it, into its patches: from there every direction within atan(3) = 71.6 degrees of the
/// normal passes the occluder's edge, and those carry sin^2(71.6) = 90% of the cosine-weighted
/// hemisphere.
constexpr float k_gap_offset = 3.0f;

/// What a shading vertex gathers with: the area-weighted mean normal, reflectance and
/// emittance of the patches that meet there.
struct VertexSurface {
    Vec3 normal = Vec3::Zero();
    /// Area-weighted mean of (patch centroid - vertex): into the surface from the vertex.
    Vec3 inward = Vec3::Zero();
    Rgb reflectance = Rgb::Zero();
    Rgb emittance = Rgb::Zero();
    float area = 0.0f;
    /// A corner of its patches lies on a contact line (Patch::contact_edges).
    bool on_contact = false;
    float reach = 0.0f;  ///< longest distance from the vertex to a corner of its patches
    /// Scene::spheres index when every patch of the vertex tessellates that sphere, else
    /// k_no_sphere.
    std::uint32_t sphere = k_no_sphere;
    static constexpr std::uint32_t k_no_sphere = 0xffffffffu;
    static constexpr std::uint32_t k_mixed = 0xfffffffeu;
};

std::vector<VertexSurface> vertex_surfaces(const mesh::Scene& scene, const mesh::PatchMesh& patches,
                                           const VertexRadiance& vertices) {
    std::vector<VertexSurface> out(vertices.positions.size());
    const std::size_t first_sphere = scene.meshes.size();
    for (std::size_t p = 0; p < patches.patches.size(); ++p) {
        const mesh::Patch& patch = patches.patches[p];
        const std::uint32_t sphere =
            patch.object >= first_sphere && patch.object - first_sphere < scene.spheres.size()
                ? static_cast<std::uint32_t>(patch.object - first_sphere)
                : VertexSurface::k_mixed;
        for (const std::uint32_t v : vertices.corners[p]) {
            VertexSurface& s = out[v];
            if (s.area == 0.0f) {
                s.sphere = sphere;
            } else if (s.sphere != sphere) {
                s.sphere = VertexSurface::k_mixed;
            }
            s.normal += patch.area * patch.normal;
            s.inward += patch.area * (patch.centroid - vertices.positions[v]);
            s.reflectance += patch.area * patch.reflectance;
            s.emittance += patch.area * patch.emittance;
            s.area += patch.area;
            for (const std::uint32_t w : patch.vertices) {
                s.reach = std::max(s.reach, (patches.positions[w] - vertices.positions[v]).norm());
            }
        }
        for (int c = 0; c < 3; ++c) {
            // Edges c and c + 2 meet at corner c.
            if (((patch.contact_edges >> c) | (patch.contact_edges >> ((c + 2) % 3))) & 1) {
                out[vertices.corners[p][c]].on_contact = true;
            }
        }
    }
    for (VertexSurface& s : out) {
        if (s.sphere == VertexSurface::k_mixed) s.sphere = VertexSurface::k_no_sphere;
        if (!(s.area > 0.0f)) continue;
        s.inward /= s.area;
        s.reflectance /= s.area;
        s.emittance /= s.area;
        const float len = s.normal.norm();
        s.normal = len > 0.0f ? Vec3(s.normal / len) : Vec3::Zero();
    }
    return out;
}

/// Where side n of a vertex at `vertex` is gathered: moved by `into` (towards its patches'
/// centroids) so that a vertex on the edge where two surfaces meet (a corner of a room, a contact
/// line) is not gathered in the other surface's plane, where its rays would graze that surface or
/// pass behind it. Where the patches around the vertex bend away from side n (the outside of a
/// tessellated sphere), their centroids lie behind the vertex's tangent plane, inside the solid:
/// the point is lifted back onto that plane, which the bent patches lie behind (measured: a
/// geodesic sphere's vertices gathered from inside it came out black).
Point3 gather_point(const Point3& vertex, const Vec3& into, const Vec3& n) {
    const float behind = into.dot(n);
    return vertex + (behind < 0.0f ? Vec3(into - behind * n) : into);
}

/// Per scene sphere: nothing that emits lies inside it, so its inside (the back of its
/// patches) is dark. Light cannot pass through a diffuse sphere; what the solve leaves there is
/// the leak of shadow rays that end just short of a facet's edge. An emitter that reaches
/// inside (a corner of an emitting triangle, or an emitting sphere that overlaps) keeps it lit.
std::vector<std::uint8_t> dark_inside_spheres(const mesh::Scene& scene,
                                              const mesh::EmitterSet& lights) {
    std::vector<std::uint8_t> dark(scene.spheres.size(), 1);
    for (std::size_t i = 0; i < scene.spheres.size(); ++i) {
        const mesh::Sphere& s = scene.spheres[i];
        for (const mesh::Emitter& e : lights.emitters()) {
            const bool inside = e.shape == mesh::Emitter::Shape::triangle
                                    ? (e.p0 - s.center).norm() < s.radius ||
                                          (e.p1 - s.center).norm() < s.radius ||
                                          (e.p2 - s.center).norm() < s.radius
                                    : (e.center - s.center).norm() < s.radius + e.radius &&
                                          !(e.center == s.center && e.radius == s.radius);
            if (inside) dark[i] = 0;
        }
    }
    return dark;
}

/// The entry of an inclusive CDF (last entry 1) that u.x() falls in, and its probability;
/// u.x() is stretched back to [0, 1) within that entry's share (when it has one), so a
/// stratified pair stays stratified on each entry.
struct Pick {
    std::size_t index;
    double share;
};
Pick pick_stretched(const std::vector<double>& cdf, Vec2& u) {
    const auto it = std::upper_bound(cdf.begin(), cdf.end(), double(u.x()));
    const std::size_t i = std::min<std::size_t>(it - cdf.begin(), cdf.size() - 1);
    const double lo = i == 0 ? 0.0 : cdf[i - 1];
    const double share = cdf[i] - lo;
    if (share > 0) {
        u.x() = std::clamp(static_cast<float>((u.x() - lo) / share), 0.0f, 0x1.fffffep-1f);
    }
    return {i, share};
}

/// The emitting patches of a bake (front sides), chosen by power: the gather's lights are the
/// surfaces the solve emitted from, so a scene given as patches alone is lit the same way.
class PatchLights {
public:
    explicit PatchLights(const mesh::PatchMesh& m) : m_mesh(&m) {
        double total = 0;
        for (std::size_t p = 0; p < m.patches.size(); ++p) {
            const mesh::Patch& patch = m.patches[p];
            const double power = double(patch.area) * double(patch.emittance.maxCoeff());
            if (!(power > 0)) continue;
            m_patches.push_back(static_cast<std::uint32_t>(p));
            total += power;
            m_cdf.push_back(total);
        }
        for (double& c : m_cdf) c /= total;
        if (!m_cdf.empty()) m_cdf.back() = 1.0;
    }
    bool empty() const { return m_patches.empty(); }

    struct Sample {
        Point3 position;
        Rgb weight;  ///< L_e cos_x / pdf (solid angle) for receiver normal n
    };
    /// A point on the emitters seen from x: u.x() picks the patch (and is stretched back to
    /// [0, 1) within its share, so stratified pairs stay stratified), then a uniform point.
    std::optional<Sample> sample(const Point3& x, const Vec3& n, Vec2 u) const {
        const auto [i, share] = pick_stretched(m_cdf, u);
        const mesh::Patch& p = m_mesh->patches[m_patches[i]];
        const auto b = sample_triangle(u);
        const Point3 y = b[0] * m_mesh->positions[p.vertices[0]] +
                         b[1] * m_mesh->positions[p.vertices[1]] +
                         b[2] * m_mesh->positions[p.vertices[2]];
        const Vec3 d = y - x;
        const float dist2 = d.squaredNorm();
        if (!(dist2 > 0.0f)) return std::nullopt;
        const Vec3 w = d / std::sqrt(dist2);
        const float cos_x = w.dot(n), cos_y = -w.dot(p.normal);
        if (!(cos_x > 0.0f) || !(cos_y > 0.0f)) return std::nullopt;
        // pdf (solid angle) = share / area * dist^2 / cos_y; L_e = emittance / pi.
        const float g = cos_x * cos_y * p.area / (static_cast<float>(share) * dist2);
        return Sample{y, p.emittance * (k_inv_pi * g)};
    }

private:
    const mesh::PatchMesh* m_mesh;
    std::vector<std::uint32_t> m_patches;
    std::vector<double> m_cdf;
};

/// The scene's emitters as seen from one gather point: each is chosen in proportion to its
/// power over (d^2 + A / pi), d the distance to its centre and A its area (about its unoccluded
/// form factor to the point), and never where it cannot light the point at all (the point
/// behind a triangle's plane, or the emitter wholly below the point's horizon). Any such
/// choice is unbiased; this one sends a room's samples to its own lamp rather than to the
/// lamps of other rooms beyond the walls, which the power table picks as often.
class NearLights {
public:
    /// Weights for point x with normal n; false when no emitter can light it.
    bool prepare(const mesh::EmitterSet& lights, const Point3& x, const Vec3& n) {
        const auto emitters = lights.emitters();
        m_cdf.resize(emitters.size());
        double total = 0;
        for (std::size_t i = 0; i < emitters.size(); ++i) {
            const mesh::Emitter& e = emitters[i];
            double w = 0;
            if (e.shape == mesh::Emitter::Shape::triangle) {
                const float above = std::max({n.dot(e.p0 - x), n.dot(e.p1 - x), n.dot(e.p2 - x)});
                if (e.normal.dot(x - e.p0) > 0.0f && above > 0.0f) {
                    const float d2 = (((e.p0 + e.p1 + e.p2) / 3.0f) - x).squaredNorm();
                    w = lights.selection_probability(std::uint32_t(i)) /
                        (double(d2) + double(e.area) * k_inv_pi);
                }
            } else if (n.dot(e.center - x) > -e.radius) {
                const float d2 = (e.center - x).squaredNorm();
                w = lights.selection_probability(std::uint32_t(i)) /
                    (double(d2) + 4.0 * double(e.radius) * double(e.radius));
            }
            total += w;
            m_cdf[i] = total;
        }
        if (!(total > 0)) return false;
        for (double& c : m_cdf) c /= total;
        m_cdf.back() = 1.0;
        return true;
    }

    /// A point on the emitters from the stratified pair u: u.x() picks the emitter and is
    /// stretched back to [0, 1) within its share, so the pair stays stratified on each light.
    std::optional<PatchLights::Sample> sample(const mesh::EmitterSet& lights, const Point3& x,
                                              const Vec3& n, Vec2 u) const {
        const auto [i, share] = pick_stretched(m_cdf, u);
        if (!(share > 0)) return std::nullopt;
        const std::optional<mesh::LightSample> light =
            lights.sample_on(std::uint32_t(i), static_cast<float>(share), x, u);
        if (!light || !(light->pdf > 0.0f)) return std::nullopt;
        const float cos_x = light->direction.dot(n);
        if (!(cos_x > 0.0f)) return std::nullopt;
        return PatchLights::Sample{light->position, light->radiance * (cos_x / light->pdf)};
    }

private:
    std::vector<double> m_cdf;
};

/// What final_gather reads, shared by its threads.
struct GatherInputs {
    const FinalGatherOptions& options;
    const PatchRayScene& geometry;
    const mesh::EmitterSet& scene_lights;
    const PatchLights& patch_lights;
    const mesh::PatchMesh& source_patches;
    const VertexRadiance& source;
    int gather_side, light_side;
};

/// The gather of one vertex side, with one thread's buffers.
class SideGather {
public:
    explicit SideGather(const GatherInputs& in)
        : m_in(in), m_rays(std::size_t(in.options.rays)), m_hits(m_rays.size()) {}

    struct Result {
        Rgb direct = Rgb::Zero();    ///< irradiance / pi from the emitters
        Rgb indirect = Rgb::Zero();  ///< mean radiance of the surfaces the cosine rays land on
        /// The nearest hit closer than `reach` on a surface within 45 degrees of facing the
        /// vertex (a near occluder); infinity when there is none.
        float near_gap = k_infinity;
        std::uint64_t shadow_rays = 0;
    };

    /// Side `side` (0 front, 1 back) of vertex v, with that side's normal n, from point x.
    /// Surfaces nearer than `reach` that face it are reported (Result::near_gap).
    Result measure(std::uint32_t v, int side, const Point3& x, const Vec3& n, float reach) {
        const FinalGatherOptions& o = m_in.options;
        const std::uint64_t key = 2 * std::uint64_t(v) + std::uint64_t(side);
        const Point3 origin = offset_ray_origin(x, n);
        Result out;

        // Direct: light samples with a shadow ray each.
        Rng light_rng(o.seed, k_stream_gather_light, key);
        m_shadow.clear();
        m_carried.clear();
        const bool use_scene = !m_in.scene_lights.empty();
        const bool lit =
            use_scene ? m_near.prepare(m_in.scene_lights, x, n) : !m_in.patch_lights.empty();
        for (int k = 0; k < o.light_samples && lit; ++k) {
            const Vec2 u = stratified_sample(k, k, m_in.light_side, light_rng);
            const std::optional<PatchLights::Sample> light =
                use_scene ? m_near.sample(m_in.scene_lights, x, n, u)
                          : m_in.patch_lights.sample(x, n, u);
            if (!light) continue;
            m_shadow.push_back(Ray{origin, light->position - origin, 0.0f, k_shadow_t_far});
            m_carried.push_back(light->weight);
        }
        if (!m_shadow.empty()) {
            out.shadow_rays = m_shadow.size();
            m_blocked.resize(m_shadow.size());
            m_in.geometry.rays.occluded(m_shadow, m_blocked);
            for (std::size_t i = 0; i < m_shadow.size(); ++i) {
                if (!m_blocked[i]) out.direct += m_carried[i];
            }
            out.direct *= k_inv_pi / static_cast<float>(o.light_samples);
        }

        // Indirect: cosine rays reading the source's radiance, less its emission.
        Rng ray_rng(o.seed, k_stream_gather_rays, key);
        const Frame frame = Frame::from_normal(n);
        for (int k = 0; k < o.rays; ++k) {
            const Vec2 u = stratified_sample(k, k, m_in.gather_side, ray_rng);
            m_rays[std::size_t(k)] =
                Ray{origin, frame.to_world(sample_cosine_hemisphere(u)), 0.0f, k_infinity};
        }
        m_in.geometry.rays.intersect(m_rays, m_hits);
        for (std::size_t k = 0; k < m_rays.size(); ++k) {
            const Hit& h = m_hits[k];
            if (!h.valid() || h.geom_id != k_patch_geom) continue;
            const bool front = m_rays[k].direction.dot(h.normal) < 0.0f;
            if (h.t < reach && std::abs(h.normal.dot(n)) >= k_facing) {
                out.near_gap = std::min(out.near_gap, h.t);
            }
            Rgb l = interpolate_radiance(m_in.source, h.prim_id, front ? 0 : 1, h.u, h.v);
            if (front) {
                l = (l - m_in.source_patches.patches[h.prim_id].emittance * k_inv_pi).max(0.0f);
            }
            out.indirect += l;
        }
        out.indirect /= static_cast<float>(o.rays);
        return out;
    }

private:
    const GatherInputs& m_in;
    std::vector<Ray> m_rays;
    std::vector<Hit> m_hits;
    std::vector<Ray> m_shadow;
    std::vector<Rgb> m_carried;
    std::vector<std::uint8_t> m_blocked;
    NearLights m_near;
};

}  // namespace

FinalGatherStats final_gather(const mesh::Scene& scene, const mesh::PatchMesh& emitters,
                              const mesh::PatchMesh& source_patches, const VertexRadiance& source,
                              const mesh::PatchMesh& patches, VertexRadiance& vertices,
                              const FinalGatherOptions& options, const ProgressFn& progress) {
    if (options.rays < 1 || options.rays > 65536) {
        throw InputError("final gather: rays must be in [1, 65536], got " +
                         std::to_string(options.rays));
    }
    if (options.light_samples < 0 || options.light_samples > 65536) {
        throw InputError("final gather: light samples must be in [0, 65536], got " +
                         std::to_string(options.light_samples));
    }
    const auto start = std::chrono::steady_clock::now();
    FinalGatherStats stats;
    const std::size_t m = vertices.positions.size();
    if (m == 0) return stats;

    // Sides are gathered where the values given are not zero (each is read before it is set).
    const VertexRadiance& given = vertices;
    const std::vector<VertexSurface> surfaces = vertex_surfaces(scene, patches, vertices);
    std::vector<std::uint8_t> anchored(m, 0);
    for (const TAnchor& a : vertices.anchors) anchored[a.vertex] = 1;

    const PatchRayScene geometry(scene, source_patches);
    // The scene's emitters (one triangle per input triangle, spheres by solid angle: the
    // fewer the pieces, the better stratified the light samples); a bare patch mesh given
    // without its scene is lit by its own emitting patches.
    const mesh::EmitterSet scene_lights(scene);
    const PatchLights patch_lights(emitters);
    const std::vector<std::uint8_t> dark_inside = dark_inside_spheres(scene, scene_lights);
    const GatherInputs inputs{options,
                              geometry,
                              scene_lights,
                              patch_lights,
                              source_patches,
                              source,
                              strata_side(options.rays),
                              strata_side(options.light_samples)};

    std::vector<std::uint8_t> gathered_sides(m, 0), offset_sides(m, 0);
    std::atomic<std::uint64_t> shadow_rays{0};
    // Chunks in order, each in parallel, so progress is reported from this thread.
    constexpr std::size_t k_chunk = 4096;
    for (std::size_t first = 0; first < m; first += k_chunk) {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(first, std::min(m, first + k_chunk), 32),
            [&](const tbb::blocked_range<std::size_t>& r) {
                prepare_thread_for_rays();
                SideGather gather(inputs);
                std::uint64_t shadow = 0;
                for (std::size_t v = r.begin(); v < r.end(); ++v) {
                    const VertexSurface& s = surfaces[v];
                    if (anchored[v] || !(s.area > 0.0f) || s.normal.isZero()) continue;
                    for (int side = 0; side < 2; ++side) {
                        const Rgb& before =
                            side == 0 ? given.radiance_front[v] : given.radiance_back[v];
                        if (!(before.maxCoeff() > 0.0f)) continue;
                        if (side == 1 && s.sphere != VertexSurface::k_no_sphere &&
                            dark_inside[s.sphere]) {
                            vertices.radiance_back[v] = vertices.indirect_back[v] = Rgb::Zero();
                            continue;
                        }
                        Vec3 n = side == 0 ? s.normal : Vec3(-s.normal);
                        Point3 x = gather_point(vertices.positions[v], k_inset * s.inward, n);
                        if (side == 0 && s.sphere != VertexSurface::k_no_sphere) {
                            // The outside of a tessellated sphere is gathered on the sphere, with
                            // its normal, at the vertex's radial projection: vertices inside a
                            // facet (refined leaves) then measure the sphere, not the facet's
                            // plane, and smooth shading does not show the facets.
                            const mesh::Sphere& sphere = scene.spheres[s.sphere];
                            const Vec3 radial = vertices.positions[v] - sphere.center;
                            if (radial.squaredNorm() > 0.0f) {
                                n = radial.normalized();
                                x = sphere.center + sphere.radius * n;
                            }
                        }
                        SideGather::Result g =
                            gather.measure(std::uint32_t(v), side, x, n, s.reach);
                        shadow += g.shadow_rays;
                        // A vertex on a contact line under a near occluder (a lamp hung just
                        // below a ceiling, on the outline its shadow edge was cut along) sits in
                        // the band the occluder darkens, about as wide as its gap. Where that
                        // band is narrower than the leaves around (their centroids' mean
                        // distance), which would spread the vertex's value over them, the
                        // vertex is gathered again past it, k_gap_offset gaps into its leaves;
                        // a wider band the leaves follow by refinement.
                        const float away = k_gap_offset * g.near_gap, depth = s.inward.norm();
                        if (s.on_contact && away < depth) {
                            const Point3 past =
                                gather_point(vertices.positions[v], (away / depth) * s.inward, n);
                            g = gather.measure(std::uint32_t(v), side, past, n, 0.0f);
                            shadow += g.shadow_rays;
                            offset_sides[v] |= std::uint8_t(1u << side);
                        }
                        const Rgb reflected = s.reflectance * g.indirect;
                        const Rgb emitted =
                            side == 0 ? Rgb(s.emittance * k_inv_pi) : Rgb(Rgb::Zero());
                        Rgb& radiance =
                            side == 0 ? vertices.radiance_front[v] : vertices.radiance_back[v];
                        Rgb& indirect_part =
                            side == 0 ? vertices.indirect_front[v] : vertices.indirect_back[v];
                        radiance = emitted + s.reflectance * g.direct + reflected;
                        indirect_part = reflected;
                        gathered_sides[v] |= std::uint8_t(1u << side);
                    }
                }
                shadow_rays += shadow;
            });
        if (progress) progress("final gather", std::min(m, first + k_chunk), m);
    }
    apply_anchors(vertices);
    const auto count = [](std::uint8_t g) { return std::size_t((g & 1u) + ((g >> 1) & 1u)); };
    for (std::size_t v = 0; v < m; ++v) {
        stats.vertex_sides += count(gathered_sides[v]);
        stats.offset_sides += count(offset_sides[v]);
    }
    stats.gather_rays =
        std::uint64_t(stats.vertex_sides + stats.offset_sides) * std::uint64_t(options.rays);
    stats.shadow_rays = shadow_rays.load();
    stats.seconds = seconds_since(start);
    return stats;
}

}  // namespace radbake::radiosity
