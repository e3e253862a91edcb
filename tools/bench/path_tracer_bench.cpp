// Path tracing throughput on the Cornell box at 256x256: samples/s and rays/s (closest-hit and
// shadow queries together), for the Sobol' and the independent sampler. Arguments: spp, and
// threads (0: all cores; 1: the calling thread only, so that CPU time is the whole cost).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <memory>

#include "tests/whitted/scene_fixtures.h"
#include "whitted/path_tracer.h"

namespace {

using namespace radbake;

void run(benchmark::State& state, whitted::SamplerKind kind) {
    const mesh::Scene scene = test::cornell_box(256, 256);
    const whitted::SceneGeometry geometry(scene);
    whitted::RenderOptions options;
    options.samples_per_pixel = static_cast<int>(state.range(0));
    options.sampler = kind;
    std::unique_ptr<tbb::global_control> limit;
    if (state.range(1) > 0) {
        limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      static_cast<std::size_t>(state.range(1)));
    }
    std::uint64_t samples = 0, rays = 0;
    for (auto _ : state) {
        const whitted::PathTraceResult r = whitted::path_trace_with_stats(geometry, options);
        benchmark::DoNotOptimize(r.image.pixels.data());
        samples += r.stats.samples;
        rays += r.stats.closest_rays + r.stats.shadow_rays;
    }
    state.counters["samples/s"] =
        benchmark::Counter(static_cast<double>(samples), benchmark::Counter::kIsRate);
    state.counters["rays/s"] =
        benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
    state.counters["rays/sample"] = static_cast<double>(rays) / static_cast<double>(samples);
}

void BM_PathTraceSobol(benchmark::State& state) { run(state, whitted::SamplerKind::sobol); }
void BM_PathTraceIndependent(benchmark::State& state) {
    run(state, whitted::SamplerKind::independent);
}

// At least 2 s each: one 16-spp render takes under a second, and a single iteration also pays
// for starting TBB's threads.
BENCHMARK(BM_PathTraceSobol)
    ->Args({16, 0})
    ->Args({16, 1})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();
BENCHMARK(BM_PathTraceIndependent)
    ->Args({16, 0})
    ->Args({16, 1})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
