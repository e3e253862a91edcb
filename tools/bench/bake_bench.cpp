// Bake time per phase for the Cornell box at about 1k, 4k and 16k patches. Each phase is its own
// benchmark so Google Benchmark times it alone; the end-to-end run reports the phases as counters.
#include <benchmark/benchmark.h>

#include "mesh/patches.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "radiosity/form_factors.h"
#include "radiosity/solvers.h"

namespace {

using namespace radbake;

const mesh::Scene& cornell_box() {
    static const mesh::Scene scene = mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json");
    return scene;
}

mesh::PatchOptions patch_options(benchmark::State& state) {
    mesh::PatchOptions options;
    options.target_count = static_cast<std::size_t>(state.range(0));
    return options;
}

void BM_Patching(benchmark::State& state) {
    std::size_t patches = 0;
    for (auto _ : state) {
        const mesh::PatchMesh mesh = mesh::make_patches(cornell_box(), patch_options(state));
        patches = mesh.patches.size();
        benchmark::DoNotOptimize(mesh.patches.data());
    }
    state.counters["patches"] = double(patches);
}

void BM_FormFactors(benchmark::State& state) {
    const mesh::PatchMesh mesh = mesh::make_patches(cornell_box(), patch_options(state));
    radiosity::FormFactorStats stats;
    for (auto _ : state) {
        const radiosity::FormFactors f =
            radiosity::compute_form_factors(cornell_box(), mesh, radiosity::FormFactorOptions{});
        stats = f.stats();
    }
    state.counters["patches"] = double(mesh.patches.size());
    state.counters["rays/s"] = benchmark::Counter(
        double(stats.rays_cast) * double(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["nonzeros"] = double(stats.nonzeros);
}

void BM_Solve(benchmark::State& state) {
    const mesh::PatchMesh mesh = mesh::make_patches(cornell_box(), patch_options(state));
    const radiosity::FormFactors f =
        radiosity::compute_form_factors(cornell_box(), mesh, radiosity::FormFactorOptions{});
    int iterations = 0;
    for (auto _ : state) {
        const radiosity::RadiositySolution s =
            radiosity::solve(mesh, f, radiosity::SolverOptions{});
        iterations = s.iterations;
    }
    state.counters["patches"] = double(mesh.patches.size());
    state.counters["sweeps"] = iterations;
}

void BM_Bake(benchmark::State& state) {
    radiosity::BakeOptions options;
    options.patches = patch_options(state);
    radiosity::PhaseSeconds seconds;
    for (auto _ : state) {
        const radiosity::Bake bake = radiosity::run_bake(cornell_box(), options);
        seconds = bake.stats.seconds;
    }
    state.counters["patching_s"] = seconds.patching;
    state.counters["form_factors_s"] = seconds.form_factors;
    state.counters["solve_s"] = seconds.solve;
    state.counters["vertex_radiance_s"] = seconds.vertex_radiance;
}

BENCHMARK(BM_Patching)->Arg(1000)->Arg(4000)->Arg(16000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FormFactors)->Arg(1000)->Arg(4000)->Arg(16000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Solve)->Arg(1000)->Arg(4000)->Arg(16000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Bake)->Arg(1000)->Arg(4000)->Arg(10000)->Arg(16000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
