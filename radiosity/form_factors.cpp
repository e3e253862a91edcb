#include "radiosity/form_factors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "mesh/errors.h"
#include "mesh/optics.h"
#include "mesh/random.h"
#include "mesh/sampling.h"
#include "radiosity/ray_scene.h"
#include "radiosity/specular_geometry.h"

namespace radbake::radiosity {
namespace {

// Rng streams, so that the draws of one estimator never depend on another's.
constexpr std::uint64_t k_stream_gather = 1;
constexpr std::uint64_t k_stream_emitter_points = 2;
constexpr std::uint64_t k_stream_shoot = 3;

// Rows per parallel task (fixed, so the split never depends on the thread count) and rows per
// progress report.
constexpr std::size_t k_form_factor_row_grain = 4;
constexpr std::size_t k_rows_per_report = 512;

using Vec3d = Eigen::Vector3d;

void check_options(const FormFactorOptions& o) {
    auto bad = [](const std::string& what) { throw InputError("form factor options: " + what); };
    if (o.rays_per_patch < 0) {
        bad("rays_per_patch must be >= 0, got " + std::to_string(o.rays_per_patch));
    }
    if (o.specular_depth < 0) {
        bad("specular_depth must be >= 0, got " + std::to_string(o.specular_depth));
    }
    if (o.emitter_receiver_samples < 0) {
        bad("emitter_receiver_samples must be >= 0, got " +
            std::to_string(o.emitter_receiver_samples));
    }
    if (o.emitter_rays_per_patch < 0) {
        bad("emitter_rays_per_patch must be >= 0, got " + std::to_string(o.emitter_rays_per_patch));
    }
}

/// The geometry every estimator reads: the Embree scene (patches as mesh 0, mirror and glass
/// triangles as mesh 1, mirror and glass spheres) and per-unknown data.
struct FormFactorScene {
    const mesh::PatchMesh& patches;
    PatchRayScene geometry;
    const RayScene* rays;                 ///< geometry.rays
    std::vector<float> area;              ///< per unknown
    std::vector<std::uint8_t> emissive;   ///< per unknown
    std::vector<std::uint32_t> emitters;  ///< emitting unknowns, ascending
    bool has_specular = false;
    const mesh::Sky* sky;

    FormFactorScene(const mesh::Scene& scene, const mesh::PatchMesh& p)
        : patches(p), geometry(scene, p), rays(&geometry.rays), sky(&scene.sky) {
        has_specular = !geometry.specular.empty();
        area.resize(2 * p.patches.size());
        emissive.assign(2 * p.patches.size(), 0);
        for (std::size_t i = 0; i < p.patches.size(); ++i) {
            area[2 * i] = area[2 * i + 1] = p.patches[i].area;
            if ((p.patches[i].emittance > 0.0f).any() && p.patches[i].area > 0.0f) {
                emissive[2 * i] = 1;
                emitters.push_back(static_cast<std::uint32_t>(2 * i));
            }
        }
    }

    Point3 vertex(std::size_t patch, int k) const {
        return patches.positions[patches.patches[patch].vertices[static_cast<std::size_t>(k)]];
    }
    Point3 point_on(std::size_t patch, const Vec2& u) const {
        const std::array<float, 3> b = sample_triangle(u);
        return b[0] * vertex(patch, 0) + b[1] * vertex(patch, 1) + b[2] * vertex(patch, 2);
    }
    Vec3 side_normal(std::uint32_t unknown) const {
        const Vec3& n = patches.patches[unknown / 2].normal;
        return (unknown & 1u) ? Vec3(-n) : n;
    }
    /// Specular material hit, or nullptr for a patch.
    const mesh::Material* specular_material(const Hit& hit) const {
        return geometry.specular_material(hit);
    }
};

/// A ray's continuation at a mirror or glass surface; false when the path ends there.
bool scatter_specular(const mesh::Material& mat, const Hit& hit, Ray& ray, Rgb& throughput,
                      Rng& rng) {
    const Vec3 d = ray.direction.normalized();
    const Point3 p = ray.origin + hit.t * ray.direction;
    const Vec3& n = hit.normal;  // front (outside) normal
    const Vec3 wo = -d;
    const bool entering = wo.dot(n) > 0.0f;
    const Vec3 facing = entering ? n : Vec3(-n);  // towards the incoming side
    Vec3 out = reflect(wo, facing);
    if (mat.type == mesh::MaterialType::mirror) {
        throughput *= mat.reflectance;
    } else {
        const float eta = entering ? mat.ior : 1.0f / mat.ior;  // eta_t / eta_i
        if (rng.uniform() >= fresnel_dielectric(wo.dot(facing), eta)) {
            // Past the critical angle fresnel_dielectric is 1, so refract always succeeds here.
            if (const std::optional<Vec3> t = refract(wo, facing, eta)) out = *t;
        }
    }
    if (!(throughput > 0.0f).any()) return false;
    ray.origin = offset_ray_origin(p, out.dot(n) > 0.0f ? n : Vec3(-n));
    ray.direction = out.normalized();
    ray.t_near = 0.0f;
    ray.t_far = k_infinity;
    return true;
}

using RowData = FormFactorRow;

/// Sorts (column, value) pairs by column and sums duplicates in their generated order.
template <class T>
void merge_sorted(std::vector<std::pair<std::uint32_t, T>>& entries,
                  std::vector<std::uint32_t>& columns, std::vector<T>& values) {
    const auto by_column = [](const auto& a, const auto& b) { return a.first < b.first; };
    if (!std::is_sorted(entries.begin(), entries.end(), by_column)) {
        std::stable_sort(entries.begin(), entries.end(), by_column);
    }
    columns.clear();
    values.clear();
    for (const auto& [c, v] : entries) {
        if (!columns.empty() && columns.back() == c) {
            values.back() += v;
        } else {
            columns.push_back(c);
            values.push_back(v);
        }
    }
}

struct PathState {
    Rgb throughput;
    int depth;
};

struct Resolved {
    int rays_per_patch, emitter_rays, receiver_samples;
    bool analytic_emitters, shoot_from_emitters;
};

/// Traces a batch of rays through mirrors and glass; `land` is called for every ray that ends on
/// a patch side (unknown, throughput, depth), `lose` for every ray that leaves the scene (with
/// its state and the ray, whose direction says where on the sky it goes).
template <class Land, class Lose>
void trace_paths(const FormFactorScene& fs, const FormFactorOptions& options,
                 std::vector<Ray>& rays, std::vector<PathState>& states, std::vector<Hit>& hits,
                 std::vector<Ray>& next_rays, std::vector<PathState>& next_states, Rng& rng,
                 RowData& stats, Land&& land, Lose&& lose) {
    while (!rays.empty()) {
        hits.resize(rays.size());
        fs.rays->intersect(rays, hits);
        stats.rays += rays.size();
        next_rays.clear();
        next_states.clear();
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const Hit& hit = hits[i];
            const PathState& s = states[i];
            if (s.depth > 0) ++stats.specular_rays;
            if (!hit.valid()) {
                lose(s, rays[i]);
                continue;
            }
            if (hit.geom_id == k_patch_geom) {
                const bool front = rays[i].direction.dot(hit.normal) < 0.0f;
                land(2 * hit.prim_id + (front ? 0u : 1u), s);
                continue;
            }
            if (!options.specular_paths || s.depth >= options.specular_depth) continue;
            Ray r = rays[i];
            Rgb throughput = s.throughput;
            if (scatter_specular(*fs.specular_material(hit), hit, r, throughput, rng)) {
                next_rays.push_back(r);
                next_states.push_back({throughput, s.depth + 1});
            }
        }
        std::swap(rays, next_rays);
        std::swap(states, next_states);
    }
}

/// Cosine-distributed rays from stratified points of side u, stratified in both.
void make_side_rays(const FormFactorScene& fs, std::uint32_t u, int count, Rng& rng,
                    std::vector<int>& perm, std::vector<Ray>& rays) {
    const std::size_t patch = u / 2;
    const Vec3 n = fs.side_normal(u);
    const Frame frame = Frame::from_normal(n);
    const Point3 v0 = fs.vertex(patch, 0), v1 = fs.vertex(patch, 1), v2 = fs.vertex(patch, 2);
    const int m = strata_side(count);
    shuffle_strata(perm, m * m, rng);
    rays.resize(static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k) {
        const int cell = k < m * m ? k : 0;
        const Vec2 ud = stratified_sample(cell, k, m, rng);
        const Vec2 up =
            stratified_sample(k < m * m ? perm[static_cast<std::size_t>(k)] : 0, k, m, rng);
        const std::array<float, 3> b = sample_triangle(up);
        Ray& r = rays[static_cast<std::size_t>(k)];
        r.origin = offset_ray_origin(b[0] * v0 + b[1] * v1 + b[2] * v2, n);
        r.direction = frame.to_world(sample_cosine_hemisphere(ud));
        r.t_near = 0.0f;
        r.t_far = k_infinity;
    }
}

/// How many times `samples` receiver points the analytic estimator takes when an emitter is
/// close compared with the receiver's size (the point-to-polygon factor then varies a lot across
/// the receiver): (3 h / r)^2 for receiver edge h at centroid distance r, between 1 and 16.
int near_multiplier(const FormFactorScene& fs, std::size_t receiver, std::size_t emitter) {
    const mesh::Patch& r = fs.patches.patches[receiver];
    const Point3 a = fs.vertex(receiver, 0), b = fs.vertex(receiver, 1), c = fs.vertex(receiver, 2);
    const float h =
        std::sqrt(std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()}));
    const float dist = (fs.patches.patches[emitter].centroid - r.centroid).norm();
    if (!(dist > 0.0f)) return 16;
    const float ratio = 3.0f * h / dist;
    return std::clamp(static_cast<int>(ratio * ratio), 1, 16);
}

/// Row u's analytic exchange with every emitter: (1/N) sum_k F(x_k -> e) V(x_k, y_k), the
/// point-to-polygon factor at stratified receiver points times a shadow ray to a stratified
/// point of the emitter. All emitters share the receiver points, so that where the emitters
/// close the receiver's hemisphere the row sums to exactly 1; N grows for the nearest emitter.
void emitter_entries(const FormFactorScene& fs, std::uint32_t u, int samples, std::uint64_t seed,
                     std::vector<std::pair<std::uint32_t, float>>& out, RowData& stats) {
    const std::size_t rp = u / 2;
    const Vec3 n = fs.side_normal(u);
    const Point3 r0 = fs.vertex(rp, 0), r1 = fs.vertex(rp, 1), r2 = fs.vertex(rp, 2);

    // Pairs that can exchange: not the emitter wholly below the receiver's horizon, nor the
    // receiver wholly behind the emitting side. Heights within `flat` (a millionth of the two
    // patches' size) count as zero, so coplanar and edge-sharing patches exchange nothing
    // through rounding.
    std::vector<std::uint32_t> facing;
    int multiplier = 1;
    const float size_r = std::sqrt(
        std::max({(r1 - r0).squaredNorm(), (r2 - r1).squaredNorm(), (r0 - r2).squaredNorm()}));
    float flat = 0.0f;
    for (const std::uint32_t e : fs.emitters) {
        const std::size_t ep = e / 2;
        if (ep == rp) continue;
        const Point3 e0 = fs.vertex(ep, 0), e1 = fs.vertex(ep, 1), e2 = fs.vertex(ep, 2);
        const Vec3& ne = fs.patches.patches[ep].normal;
        const float size_e = std::sqrt(
            std::max({(e1 - e0).squaredNorm(), (e2 - e1).squaredNorm(), (e0 - e2).squaredNorm()}));
        const float tol = 1e-6f * (size_r + size_e);
        if (std::max({(e0 - r0).dot(n), (e1 - r0).dot(n), (e2 - r0).dot(n)}) <= tol) continue;
        if (std::max({(r0 - e0).dot(ne), (r1 - e0).dot(ne), (r2 - e0).dot(ne)}) <= tol) continue;
        flat = std::max(flat, tol);
        facing.push_back(e);
        multiplier = std::max(multiplier, near_multiplier(fs, rp, ep));
    }
    if (facing.empty()) return;

    Rng rng(seed, k_stream_emitter_points, u);
    const int count = samples * multiplier;
    const int m = strata_side(count);
    std::vector<Point3> xs(static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k)
        xs[static_cast<std::size_t>(k)] = fs.point_on(rp, stratified_sample(k, k, m, rng));

    std::vector<Ray> shadow;
    std::vector<float> weight;
    std::vector<std::uint32_t> owner;
    std::vector<int> perm;
    const float inv_count = 1.0f / static_cast<float>(count);
    for (const std::uint32_t e : facing) {
        const std::size_t ep = e / 2;
        const Point3 e0 = fs.vertex(ep, 0), e1 = fs.vertex(ep, 1), e2 = fs.vertex(ep, 2);
        const Vec3& ne = fs.patches.patches[ep].normal;
        shuffle_strata(perm, m * m, rng);
        for (int k = 0; k < count; ++k) {
            const Point3& x = xs[static_cast<std::size_t>(k)];
            if ((x - e0).dot(ne) <= flat) continue;
            const double f = point_triangle_form_factor(x, n, e0, e1, e2);
            if (!(f > 0.0)) continue;
            const Point3 y = fs.point_on(
                ep,
                stratified_sample(k < m * m ? perm[static_cast<std::size_t>(k)] : 0, k, m, rng));
            const Point3 from = offset_ray_origin(x, n);
            const Point3 to = offset_ray_origin(y, ne);
            shadow.push_back(Ray{from, to - from, 0.0f, 1.0f});
            weight.push_back(static_cast<float>(f) * inv_count);
            owner.push_back(e);
        }
    }
    if (shadow.empty()) return;
    std::vector<std::uint8_t> blocked(shadow.size());
    fs.rays->occluded(shadow, blocked);
    stats.shadow_rays += shadow.size();
    stats.rays += shadow.size();
    for (std::size_t i = 0; i < shadow.size(); ++i) {
        if (blocked[i]) continue;
        if (out.empty() || out.back().first != owner[i]) out.emplace_back(owner[i], 0.0f);
        out.back().second += weight[i];
    }
}

/// Gathering row u: its rays, plus the analytic emitter exchange when that is on.
RowData compute_row(const FormFactorScene& fs, const FormFactorOptions& options,
                    const Resolved& res, std::uint32_t u) {
    RowData row;
    const int count = res.rays_per_patch;
    if (fs.area[u] <= 0.0f || count == 0) return row;
    Rng rng(options.seed, k_stream_gather, u);
    // Buffers reused by each worker thread from row to row (they hold no results between rows).
    thread_local struct {
        std::vector<int> perm;
        std::vector<Ray> rays, next_rays;
        std::vector<PathState> states, next_states;
        std::vector<Hit> hits;
        std::vector<std::uint32_t> plain;
        std::vector<std::pair<std::uint32_t, Rgb>> colored;
        std::vector<std::pair<std::uint32_t, float>> scalar;
    } scratch;
    auto& rays = scratch.rays;
    auto& states = scratch.states;
    auto& plain = scratch.plain;
    auto& colored = scratch.colored;
    make_side_rays(fs, u, count, rng, scratch.perm, rays);
    states.assign(rays.size(), PathState{Rgb::Ones(), 0});
    plain.clear();
    colored.clear();
    double lost = 0.0;
    Eigen::Array3d sky = Eigen::Array3d::Zero();
    trace_paths(
        fs, options, rays, states, scratch.hits, scratch.next_rays, scratch.next_states, rng, row,
        [&](std::uint32_t v, const PathState& s) {
            if (fs.emissive[v]) {
                if (s.depth == 0 && res.analytic_emitters) return;
                if (s.depth > 0 && res.shoot_from_emitters) return;
            }
            if (s.depth == 0) {
                plain.push_back(v);
            } else {
                colored.emplace_back(v, s.throughput);
            }
        },
        [&](const PathState& s, const Ray& ray) {
            ++row.lost_rays;
            lost += s.depth == 0 ? 1.0 : static_cast<double>(s.throughput.mean());
            if (fs.sky->present()) {
                sky += (s.throughput * fs.sky->radiance_from(ray.direction.normalized()))
                           .cast<double>();
            }
        });
    const float inv_k = 1.0f / static_cast<float>(count);
    row.lost = static_cast<float>(lost / count);
    // Cosine-distributed rays: irradiance = pi x the mean radiance they bring.
    row.sky = (sky * (k_pi / count)).cast<float>();

    auto& scalar = scratch.scalar;
    scalar.clear();
    std::sort(plain.begin(), plain.end());
    for (std::size_t i = 0; i < plain.size();) {
        std::size_t j = i;
        while (j < plain.size() && plain[j] == plain[i]) ++j;
        scalar.emplace_back(plain[i], static_cast<float>(j - i) * inv_k);
        i = j;
    }
    if (res.analytic_emitters && !fs.emitters.empty()) {
        emitter_entries(fs, u, res.receiver_samples, options.seed, scalar, row);
    }
    merge_sorted(scalar, row.columns, row.values);
    for (auto& c : colored) c.second *= inv_k;
    merge_sorted(colored, row.rgb_columns, row.rgb_values);
    return row;
}

/// Light from emitter e that reaches diffuse sides through mirrors and glass, shot from e:
/// entries (v, e) of weight A_e throughput / (A_v K) by reciprocity. Also counts, for the
/// statistics, the rays landing directly (`direct`) and the specular throughput landing.
struct ShotData {
    std::vector<RgbFormFactorEntry> entries;
    double direct = 0.0, specular = 0.0;
    RowData counts;
};

ShotData shoot_emitter(const FormFactorScene& fs, const FormFactorOptions& options, int count,
                       std::uint32_t e) {
    ShotData shot;
    Rng rng(options.seed, k_stream_shoot, e);
    std::vector<int> perm;
    std::vector<Ray> rays;
    make_side_rays(fs, e, count, rng, perm, rays);
    std::vector<PathState> states(rays.size(), PathState{Rgb::Ones(), 0});
    std::vector<Hit> hits;
    std::vector<Ray> next_rays;
    std::vector<PathState> next_states;
    std::vector<std::pair<std::uint32_t, Rgb>> landed;
    const float scale = fs.area[e] / static_cast<float>(count);
    trace_paths(
        fs, options, rays, states, hits, next_rays, next_states, rng, shot.counts,
        [&](std::uint32_t v, const PathState& s) {
            if (s.depth == 0) {
                shot.direct += 1.0;
                return;
            }
            shot.specular += luminance(s.throughput);
            if (fs.area[v] > 0.0f) landed.emplace_back(v, s.throughput * (scale / fs.area[v]));
        },
        [](const PathState&, const Ray&) {});
    std::vector<std::uint32_t> cols;
    std::vector<Rgb> vals;
    merge_sorted(landed, cols, vals);
    for (std::size_t i = 0; i < cols.size(); ++i) shot.entries.push_back({cols[i], e, vals[i]});
    return shot;
}

template <class T>
std::uint64_t vector_bytes(const std::vector<T>& v) {
    return static_cast<std::uint64_t>(v.capacity() * sizeof(T));
}

}  // namespace

double point_triangle_form_factor(const Point3& x, const Vec3& n, const Point3& a, const Point3& b,
                                  const Point3& c) {
    const Vec3d nd = n.cast<double>();
    const Vec3d xd = x.cast<double>();
    const std::array<Vec3d, 3> tri{a.cast<double>() - xd, b.cast<double>() - xd,
                                   c.cast<double>() - xd};
    // Clip the triangle to the receiver's upper half-space (Sutherland-Hodgman, one plane).
    std::array<Vec3d, 4> poly;
    int count = 0;
    for (int i = 0; i < 3; ++i) {
        const Vec3d& p = tri[static_cast<std::size_t>(i)];
        const Vec3d& q = tri[static_cast<std::size_t>((i + 1) % 3)];
        const double hp = p.dot(nd), hq = q.dot(nd);
        if (hp >= 0.0) poly[static_cast<std::size_t>(count++)] = p;
        if ((hp >= 0.0) != (hq >= 0.0)) {
            poly[static_cast<std::size_t>(count++)] = p + (hp / (hp - hq)) * (q - p);
        }
    }
    if (count < 3) return 0.0;
    // Lambert: F = (1 / 2 pi) sum_k angle(R_k, R_k+1) n . unit(R_k x R_k+1).
    double sum = 0.0;
    for (int i = 0; i < count; ++i) {
        const Vec3d& p = poly[static_cast<std::size_t>(i)];
        const Vec3d& q = poly[static_cast<std::size_t>((i + 1) % count)];
        const Vec3d cr = p.cross(q);
        const double len = cr.norm();
        if (len <= 0.0) continue;
        sum += std::atan2(len, p.dot(q)) * nd.dot(cr) / len;
    }
    return std::fabs(sum) / (2.0 * 3.14159265358979323846);
}

FormFactors::FormFactors(std::size_t unknowns, std::vector<FormFactorEntry> entries,
                         std::vector<RgbFormFactorEntry> rgb_entries, std::vector<float> area,
                         std::vector<float> lost, FormFactorStats stats)
    : m_area(std::move(area)), m_lost(std::move(lost)), m_stats(stats) {
    if (m_area.size() != unknowns)
        throw InputError("form factors: area needs one value per unknown");
    if (m_lost.empty()) m_lost.assign(unknowns, 0.0f);
    if (m_lost.size() != unknowns)
        throw InputError("form factors: lost needs one value per unknown");
    auto by_position = [](const auto& a, const auto& b) {
        return a.row != b.row ? a.row < b.row : a.column < b.column;
    };
    std::stable_sort(entries.begin(), entries.end(), by_position);
    std::stable_sort(rgb_entries.begin(), rgb_entries.end(), by_position);
    for (const auto& e : entries) {
        if (e.row >= unknowns || e.column >= unknowns)
            throw InputError("form factors: entry out of range");
    }
    for (const auto& e : rgb_entries) {
        if (e.row >= unknowns || e.column >= unknowns)
            throw InputError("form factors: entry out of range");
    }
    m_row_start.assign(unknowns + 1, 0);
    m_rgb_row_start.assign(unknowns + 1, 0);
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const auto& e = entries[i];
        if (i > 0 && entries[i - 1].row == e.row && entries[i - 1].column == e.column) {
            m_values.back() += e.value;
            continue;
        }
        m_columns.push_back(e.column);
        m_values.push_back(e.value);
        ++m_row_start[e.row + 1];
    }
    for (std::size_t i = 0; i < rgb_entries.size(); ++i) {
        const auto& e = rgb_entries[i];
        if (i > 0 && rgb_entries[i - 1].row == e.row && rgb_entries[i - 1].column == e.column) {
            m_rgb_values.back() += e.value;
            continue;
        }
        m_rgb_columns.push_back(e.column);
        m_rgb_values.push_back(e.value);
        ++m_rgb_row_start[e.row + 1];
    }
    for (std::size_t r = 0; r < unknowns; ++r) {
        m_row_start[r + 1] += m_row_start[r];
        m_rgb_row_start[r + 1] += m_rgb_row_start[r];
    }
    finish();
}

void FormFactors::finish() {
    const std::size_t n = m_area.size();
    std::vector<Eigen::Array3d> received(n, Eigen::Array3d::Zero());
    for (std::size_t r = 0; r < n; ++r) {
        const double a = m_area[r];
        for (std::uint64_t k = m_row_start[r]; k < m_row_start[r + 1]; ++k) {
            received[m_columns[k]] += a * static_cast<double>(m_values[k]);
        }
        for (std::uint64_t k = m_rgb_row_start[r]; k < m_rgb_row_start[r + 1]; ++k) {
            received[m_rgb_columns[k]] += a * m_rgb_values[k].cast<double>();
        }
    }
    m_unreceived.assign(n, Rgb::Zero());
    for (std::size_t v = 0; v < n; ++v) {
        if (m_area[v] > 0.0f) m_unreceived[v] = (1.0 - received[v] / m_area[v]).cast<float>();
    }
    m_stats.nonzeros = m_columns.size() + m_rgb_columns.size();
    m_stats.rgb_nonzeros = m_rgb_columns.size();
    m_stats.bytes = vector_bytes(m_row_start) + vector_bytes(m_columns) + vector_bytes(m_values) +
                    vector_bytes(m_rgb_row_start) + vector_bytes(m_rgb_columns) +
                    vector_bytes(m_rgb_values) + vector_bytes(m_area) + vector_bytes(m_lost) +
                    vector_bytes(m_unreceived);
}

Rgb FormFactors::at(std::size_t row, std::size_t column) const {
    Rgb f = Rgb::Zero();
    const auto cols = columns(row);
    const auto it = std::lower_bound(cols.begin(), cols.end(), column);
    if (it != cols.end() && *it == column)
        f += values(row)[static_cast<std::size_t>(it - cols.begin())];
    const auto rcols = rgb_columns(row);
    const auto rit = std::lower_bound(rcols.begin(), rcols.end(), column);
    if (rit != rcols.end() && *rit == column)
        f += rgb_values(row)[static_cast<std::size_t>(rit - rcols.begin())];
    return f;
}

Rgb FormFactors::row_sum(std::size_t row) const {
    double s = 0.0;
    for (const float v : values(row)) s += v;
    Eigen::Array3d c = Eigen::Array3d::Constant(s);
    for (const Rgb& v : rgb_values(row)) c += v.cast<double>();
    return c.cast<float>();
}

std::vector<Ray> gathering_rays(const mesh::PatchMesh& patches, const FormFactorOptions& options,
                                std::uint32_t first, std::uint32_t count) {
    check_options(options);
    const FormFactorScene fs(mesh::Scene{}, patches);
    const int k = options.rays_per_patch > 0 ? options.rays_per_patch : k_default_rays_per_patch;
    std::vector<Ray> all, row;
    std::vector<int> perm;
    const auto end = std::min<std::uint64_t>(fs.area.size(), std::uint64_t(first) + count);
    for (std::uint64_t u = first; u < end; ++u) {
        if (fs.area[u] <= 0.0f) continue;
        Rng rng(options.seed, k_stream_gather, u);
        make_side_rays(fs, static_cast<std::uint32_t>(u), k, rng, perm, row);
        all.insert(all.end(), row.begin(), row.end());
    }
    return all;
}

FormFactors compute_form_factors(const mesh::Scene& scene, const mesh::PatchMesh& patches,
                                 const FormFactorOptions& options, const ProgressFn& progress,
                                 FormFactorRowStore* store) {
    check_options(options);
    const auto start = std::chrono::steady_clock::now();
    const FormFactorScene fs(scene, patches);
    const std::size_t unknowns = 2 * patches.patches.size();

    Resolved res{};
    res.rays_per_patch =
        options.rays_per_patch > 0 ? options.rays_per_patch : k_default_rays_per_patch;
    res.emitter_rays = options.emitter_rays_per_patch > 0 ? options.emitter_rays_per_patch
                                                          : k_default_emitter_rays_per_patch;
    res.receiver_samples = options.emitter_receiver_samples > 0
                               ? options.emitter_receiver_samples
                               : k_default_emitter_receiver_samples;
    res.analytic_emitters = options.analytic_emitters && !fs.emitters.empty() &&
                            fs.emitters.size() * static_cast<std::size_t>(res.receiver_samples) <=
                                k_analytic_emitter_budget;
    res.shoot_from_emitters = res.analytic_emitters && options.specular_paths && fs.has_specular &&
                              options.specular_depth > 0;

    std::vector<RowData> rows(unknowns);
    const std::uint64_t total = unknowns + (res.shoot_from_emitters ? fs.emitters.size() : 0);
    const std::size_t restored = store ? store->restore(rows) : 0;
    if (restored > unknowns) throw InputError("form factors: more rows restored than unknowns");
    if (progress && restored > 0) progress("form factors", restored, total);
    for (std::size_t begin = restored; begin < unknowns; begin += k_rows_per_report) {
        const std::size_t end = std::min(unknowns, begin + k_rows_per_report);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, k_form_factor_row_grain),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              prepare_thread_for_rays();
                              for (std::size_t u = r.begin(); u < r.end(); ++u) {
                                  rows[u] =
                                      compute_row(fs, options, res, static_cast<std::uint32_t>(u));
                              }
                          });
        if (store) store->computed(begin, std::span(rows).subspan(begin, end - begin));
        if (progress) progress("form factors", end, total);
    }
    if (store) store->finished();

    std::vector<ShotData> shots(res.shoot_from_emitters ? fs.emitters.size() : 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, shots.size(), 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          prepare_thread_for_rays();
                          for (std::size_t i = r.begin(); i < r.end(); ++i) {
                              shots[i] =
                                  shoot_emitter(fs, options, res.emitter_rays, fs.emitters[i]);
                          }
                      });
    if (progress && !shots.empty()) progress("form factors", total, total);

    FormFactorStats stats;
    stats.rays_per_patch = res.rays_per_patch;
    stats.emitter_rays_per_patch = res.shoot_from_emitters ? res.emitter_rays : 0;
    stats.emitter_receiver_samples = res.analytic_emitters ? res.receiver_samples : 0;
    stats.emitters = fs.emitters.size();

    // Shot entries join the RGB rows; they never collide with gathered ones (those skip emitters).
    std::vector<RgbFormFactorEntry> shot_entries;
    double shot_direct = 0.0, shot_specular = 0.0;
    for (std::size_t i = 0; i < shots.size(); ++i) {
        const std::uint32_t e = fs.emitters[i];
        const double weight = fs.area[e] * luminance(patches.patches[e / 2].emittance) /
                              static_cast<double>(res.emitter_rays);
        shot_direct += weight * shots[i].direct;
        shot_specular += weight * shots[i].specular;
        shot_entries.insert(shot_entries.end(), shots[i].entries.begin(), shots[i].entries.end());
        stats.rays_cast += shots[i].counts.rays;
        stats.specular_rays += shots[i].counts.specular_rays;
    }
    std::stable_sort(shot_entries.begin(), shot_entries.end(),
                     [](const auto& a, const auto& b) { return a.row < b.row; });

    FormFactors ff;
    ff.m_area = fs.area;
    ff.m_lost.resize(unknowns);
    if (scene.sky.present()) ff.m_sky.resize(unknowns, Rgb::Zero());
    ff.m_row_start.assign(unknowns + 1, 0);
    ff.m_rgb_row_start.assign(unknowns + 1, 0);
    std::uint64_t nnz = 0, rgb_nnz = 0;
    for (const RowData& r : rows) {
        nnz += r.columns.size();
        rgb_nnz += r.rgb_columns.size();
    }
    ff.m_columns.reserve(nnz);
    ff.m_values.reserve(nnz);
    ff.m_rgb_columns.reserve(rgb_nnz + shot_entries.size());
    ff.m_rgb_values.reserve(rgb_nnz + shot_entries.size());
    double gathered_specular = 0.0, gathered_all = 0.0;
    std::size_t s = 0;
    std::vector<std::pair<std::uint32_t, Rgb>> merged;
    std::vector<std::uint32_t> mcols;
    std::vector<Rgb> mvals;
    for (std::size_t u = 0; u < unknowns; ++u) {
        RowData& r = rows[u];
        ff.m_lost[u] = r.lost;
        if (!ff.m_sky.empty()) ff.m_sky[u] = r.sky;
        ff.m_columns.insert(ff.m_columns.end(), r.columns.begin(), r.columns.end());
        ff.m_values.insert(ff.m_values.end(), r.values.begin(), r.values.end());
        ff.m_row_start[u + 1] = ff.m_columns.size();
        merged.clear();
        for (std::size_t k = 0; k < r.rgb_columns.size(); ++k)
            merged.emplace_back(r.rgb_columns[k], r.rgb_values[k]);
        for (; s < shot_entries.size() && shot_entries[s].row == u; ++s) {
            merged.emplace_back(shot_entries[s].column, shot_entries[s].value);
        }
        merge_sorted(merged, mcols, mvals);
        ff.m_rgb_columns.insert(ff.m_rgb_columns.end(), mcols.begin(), mcols.end());
        ff.m_rgb_values.insert(ff.m_rgb_values.end(), mvals.begin(), mvals.end());
        ff.m_rgb_row_start[u + 1] = ff.m_rgb_columns.size();

        double plain = 0.0, colored = 0.0;
        for (const float v : r.values) plain += v;
        for (const Rgb& v : r.rgb_values) colored += luminance(v);
        gathered_specular += fs.area[u] * colored;
        gathered_all += fs.area[u] * (plain + colored);
        stats.rays_cast += r.rays;
        stats.rays_lost += r.lost_rays;
        stats.shadow_rays += r.shadow_rays;
        stats.specular_rays += r.specular_rays;
        r = RowData{};
    }
    if (!shots.empty()) {
        stats.specular_energy_fraction =
            shot_direct + shot_specular > 0.0 ? shot_specular / (shot_direct + shot_specular) : 0.0;
    } else {
        stats.specular_energy_fraction =
            gathered_all > 0.0 ? gathered_specular / gathered_all : 0.0;
    }
    ff.m_stats = stats;
    ff.finish();
    ff.m_stats.seconds = seconds_since(start);
    return ff;
}

}  // namespace radbake::radiosity
