// Form-factor throughput on the Cornell box at about 10,000 patches, against Embree's raw
// throughput on the same rays: the share of the time spent outside Embree is our overhead.
#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <memory>
#include <string>

#include "mesh/patches.h"
#include "mesh/scene_loader.h"
#include "radiosity/form_factors.h"
#include "radiosity/ray_scene.h"
#include "radiosity/solvers.h"

namespace {

using namespace radbake;

struct Cornell {
    mesh::Scene scene;
    mesh::PatchMesh patches;
};

const Cornell& cornell() {
    static const Cornell c = [] {
        Cornell out;
        out.scene = mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json");
        mesh::PatchOptions po;
        po.target_count = 10000;
        out.patches = mesh::make_patches(out.scene, po);
        return out;
    }();
    return c;
}

/// Plain gathering rays only: no emitter estimator, no specular paths (there are none here).
radiosity::FormFactorOptions rays_only() {
    radiosity::FormFactorOptions o;
    o.analytic_emitters = false;
    o.specular_paths = false;
    return o;
}

void report(benchmark::State& state, const radiosity::FormFactorStats& s) {
    state.counters["patches"] = static_cast<double>(cornell().patches.patches.size());
    state.counters["rays"] = static_cast<double>(s.rays_cast);
    state.counters["shadow_rays"] = static_cast<double>(s.shadow_rays);
    state.counters["rays_per_s"] = benchmark::Counter(
        static_cast<double>(s.rays_cast) * static_cast<double>(state.iterations()),
        benchmark::Counter::kIsRate);
    state.counters["nonzeros"] = static_cast<double>(s.nonzeros);
    state.counters["MB"] = static_cast<double>(s.bytes) / (1 << 20);
}

/// compute_form_factors with gathering rays only: the same rays as BM_EmbreeRaw.
void BM_FormFactorsRaysOnly(benchmark::State& state) {
    const Cornell& c = cornell();
    radiosity::FormFactorStats stats;
    for (auto _ : state) {
        const radiosity::FormFactors ff =
            radiosity::compute_form_factors(c.scene, c.patches, rays_only());
        stats = ff.stats();
        benchmark::DoNotOptimize(ff.all_values().data());
    }
    report(state, stats);
}

/// The defaults a bake uses: gathering rays, analytic emitters with shadow rays.
void BM_FormFactorsDefaults(benchmark::State& state) {
    const Cornell& c = cornell();
    radiosity::FormFactorStats stats;
    for (auto _ : state) {
        const radiosity::FormFactors ff =
            radiosity::compute_form_factors(c.scene, c.patches, radiosity::FormFactorOptions{});
        stats = ff.stats();
        benchmark::DoNotOptimize(ff.all_values().data());
    }
    report(state, stats);
}

/// Embree alone on the rays of BM_FormFactorsRaysOnly, through the same span API, in rows of the
/// same size and the same TBB split; the scene is the patches (the Cornell box has no mirrors).
void BM_EmbreeRaw(benchmark::State& state) {
    const Cornell& c = cornell();
    const radiosity::FormFactorOptions o = rays_only();
    const auto unknowns = static_cast<std::uint32_t>(2 * c.patches.patches.size());
    const std::vector<radiosity::Ray> rays = radiosity::gathering_rays(c.patches, o, 0, unknowns);
    std::vector<std::array<std::uint32_t, 3>> triangles;
    for (const auto& p : c.patches.patches) triangles.push_back(p.vertices);
    const std::array<radiosity::TriangleSet, 1> sets{
        radiosity::TriangleSet{c.patches.positions, triangles}};
    const radiosity::RayScene scene(sets, {});
    const std::size_t per_row = radiosity::k_default_rays_per_patch;
    const std::size_t rows = rays.size() / per_row;
    std::vector<radiosity::Hit> hits(rays.size());
    for (auto _ : state) {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, rows, 4),
            [&](const tbb::blocked_range<std::size_t>& r) {
                radiosity::prepare_thread_for_rays();
                for (std::size_t row = r.begin(); row < r.end(); ++row) {
                    const std::span<const radiosity::Ray> in(rays.data() + row * per_row, per_row);
                    scene.intersect(in, std::span(hits.data() + row * per_row, per_row));
                }
            });
        benchmark::DoNotOptimize(hits.data());
    }
    state.counters["rays"] = static_cast<double>(rays.size());
    state.counters["rays_per_s"] = benchmark::Counter(
        static_cast<double>(rays.size()) * static_cast<double>(state.iterations()),
        benchmark::Counter::kIsRate);
}

/// The default form factors of the Cornell box, computed once for all solver benchmarks.
const radiosity::FormFactors& cornell_form_factors() {
    static const radiosity::FormFactors ff = radiosity::compute_form_factors(
        cornell().scene, cornell().patches, radiosity::FormFactorOptions{});
    return ff;
}

/// One solver (the benchmark's argument, a radiosity::SolverMethod) to the default tolerance.
void BM_Solve(benchmark::State& state) {
    const Cornell& c = cornell();
    const radiosity::FormFactors& ff = cornell_form_factors();
    radiosity::SolverOptions o;
    o.method = static_cast<radiosity::SolverMethod>(state.range(0));
    state.SetLabel(std::string(radiosity::solver_method_name(o.method)));
    int iterations = 0;
    for (auto _ : state) {
        const radiosity::RadiositySolution s = radiosity::solve(c.patches, ff, o);
        iterations = s.iterations;
        benchmark::DoNotOptimize(s.radiosity.data());
    }
    state.counters["sweeps"] = iterations;
}

BENCHMARK(BM_EmbreeRaw)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_FormFactorsRaysOnly)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_FormFactorsDefaults)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_Solve)
    ->Arg(static_cast<int>(radiosity::SolverMethod::gauss_seidel))
    ->Arg(static_cast<int>(radiosity::SolverMethod::jacobi))
    ->Arg(static_cast<int>(radiosity::SolverMethod::progressive))
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
