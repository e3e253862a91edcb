#include "radiosity/area_form_factor.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/random.h"
#include "mesh/sampling.h"
#include "radiosity/ray_scene.h"

namespace radbake::radiosity {
namespace {

constexpr std::uint64_t k_stream_pairs = 11;
// Pairs per parallel task (fixed, so results do not depend on the thread count).
constexpr int k_pairs_per_task = 4096;

std::vector<std::array<std::uint32_t, 3>> triangles_of(const mesh::PatchMesh& patches) {
    std::vector<std::array<std::uint32_t, 3>> t;
    t.reserve(patches.patches.size());
    for (const mesh::Patch& p : patches.patches) t.push_back(p.vertices);
    return t;
}

std::unique_ptr<RayScene> build_rays(const mesh::PatchMesh& patches) {
    const auto triangles = triangles_of(patches);
    const std::array<TriangleSet, 1> sets{TriangleSet{patches.positions, triangles}};
    return std::make_unique<RayScene>(sets, std::span<const SphereShape>{});
}

Point3 point_on(const mesh::PatchMesh& m, std::uint32_t patch, const Vec2& u) {
    const std::array<float, 3> b = sample_triangle(u);
    const auto& v = m.patches[patch].vertices;
    return b[0] * m.positions[v[0]] + b[1] * m.positions[v[1]] + b[2] * m.positions[v[2]];
}

}  // namespace

AreaFormFactor::AreaFormFactor(const mesh::PatchMesh& patches)
    : m_patches(&patches), m_rays(build_rays(patches)) {}
AreaFormFactor::~AreaFormFactor() = default;
AreaFormFactor::AreaFormFactor(AreaFormFactor&&) noexcept = default;

double AreaFormFactor::operator()(std::uint32_t from, std::uint32_t to,
                                  const AreaFormFactorOptions& options) const {
    const mesh::PatchMesh& m = *m_patches;
    const std::size_t unknowns = 2 * m.patches.size();
    if (options.samples < 1) {
        throw InputError("area form factor options: samples must be >= 1, got " +
                         std::to_string(options.samples));
    }
    if (from >= unknowns || to >= unknowns) {
        throw InputError("area form factor: unknown " + std::to_string(std::max(from, to)) +
                         " out of range (" + std::to_string(unknowns) + " unknowns)");
    }
    const std::uint32_t pi = from / 2, pj = to / 2;
    if (pi == pj) return 0.0;
    const Vec3 ni = (from & 1u) ? Vec3(-m.patches[pi].normal) : m.patches[pi].normal;
    const Vec3 nj = (to & 1u) ? Vec3(-m.patches[pj].normal) : m.patches[pj].normal;
    const double area_j = m.patches[pj].area;

    // Stratified pairs: sample k takes cell k on patch i and cell perm[k] on patch j of an
    // m x m grid (a random pairing, so the 4D integrand is not sampled on a diagonal).
    const int side = strata_side(options.samples);
    const int strata = side * side;
    Rng perm_rng(options.seed, k_stream_pairs, hash_key(from, to));
    std::vector<int> perm;
    shuffle_strata(perm, strata, perm_rng);

    const int tasks = (options.samples + k_pairs_per_task - 1) / k_pairs_per_task;
    std::vector<double> partial(static_cast<std::size_t>(tasks), 0.0);
    tbb::parallel_for(tbb::blocked_range<int>(0, tasks, 1), [&](const tbb::blocked_range<int>& r) {
        prepare_thread_for_rays();
        std::vector<Ray> rays;
        std::vector<double> weight;
        std::vector<std::uint8_t> blocked;
        for (int task = r.begin(); task < r.end(); ++task) {
            Rng rng(options.seed, hash_key(from, to), static_cast<std::uint64_t>(task));
            rays.clear();
            weight.clear();
            const int begin = task * k_pairs_per_task;
            const int end = std::min(options.samples, begin + k_pairs_per_task);
            for (int k = begin; k < end; ++k) {
                const int cell_j = k < strata ? perm[static_cast<std::size_t>(k)] : 0;
                const Vec2 ui = stratified_sample(k, k, side, rng);
                const Vec2 uj = stratified_sample(cell_j, k, side, rng);
                const Point3 x = point_on(m, pi, ui);
                const Point3 y = point_on(m, pj, uj);
                const Eigen::Vector3d d = (y - x).cast<double>();
                const double r2 = d.squaredNorm();
                if (!(r2 > 0.0)) continue;
                const double len = std::sqrt(r2);
                const double cos_i = ni.cast<double>().dot(d) / len;
                const double cos_j = -nj.cast<double>().dot(d) / len;
                if (cos_i <= 0.0 || cos_j <= 0.0) continue;
                const double w = cos_i * cos_j / (3.14159265358979323846 * r2);
                if (!options.visibility) {
                    partial[static_cast<std::size_t>(task)] += w;
                    continue;
                }
                const Point3 a = offset_ray_origin(x, ni);
                const Point3 b = offset_ray_origin(y, nj);
                rays.push_back(Ray{a, b - a, 0.0f, 1.0f});
                weight.push_back(w);
            }
            if (rays.empty()) continue;
            blocked.resize(rays.size());
            m_rays->occluded(rays, blocked);
            double sum = 0.0;
            for (std::size_t i = 0; i < rays.size(); ++i) {
                if (!blocked[i]) sum += weight[i];
            }
            partial[static_cast<std::size_t>(task)] += sum;
        }
    });
    double total = 0.0;
    for (const double p : partial) total += p;
    return total * area_j / options.samples;
}

}  // namespace radbake::radiosity
