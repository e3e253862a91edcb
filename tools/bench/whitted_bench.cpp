// What baking buys on the diffuse Cornell box at 256x256: the Whitted render time on the default
// bake (16 spp) and the time the path tracer needs to reach the same relMSE against a reference.
// The reference is RADBAKE_BENCH_REFERENCE (a 256x256 EXR of data/cornell-box, e.g. made with
// `radbake render data/cornell-box/scene.json --spp 4096 -o ref.exr`) when set, else a
// 1024-spp path-traced render made once at start-up (minutes on 2 cores).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <memory>

#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "whitted/compare.h"
#include "whitted/path_tracer.h"
#include "whitted/whitted_renderer.h"

namespace {

using namespace radbake;

struct Fixture {
    mesh::Scene scene;
    radiosity::Bake bake;
    radbake::Image reference;

    Fixture() {
        mesh::LoadOptions load;
        load.width = load.height = 256;
        scene = mesh::load_scene(std::string(RADBAKE_DATA_DIR) + "/cornell-box/scene.json", load);
        bake = radiosity::run_bake(scene, radiosity::BakeOptions{});
        if (const char* path = std::getenv("RADBAKE_BENCH_REFERENCE")) {
            reference = radbake::read_exr(path);
        } else {
            whitted::RenderOptions options;
            options.samples_per_pixel = 1024;
            options.seed = 99;
            reference = whitted::path_trace(scene, options);
        }
    }
};

const Fixture& fixture() {
    static const Fixture f;
    return f;
}

whitted::WhittedOptions whitted_options(int gi) {
    whitted::WhittedOptions options;
    options.samples_per_pixel = 16;
    options.gi = gi == 0 ? whitted::GiMode::baked : whitted::GiMode::direct_baked;
    return options;
}

void BM_WhittedOnBake(benchmark::State& state) {
    const Fixture& f = fixture();
    const whitted::WhittedRenderer renderer(f.scene, f.bake);
    const whitted::WhittedOptions options = whitted_options(static_cast<int>(state.range(0)));
    radbake::Image image;
    for (auto _ : state) {
        image = renderer.render(options);
        benchmark::DoNotOptimize(image.pixels.data());
    }
    state.counters["relMSE"] = whitted::compare_images(image, f.reference).relmse;
    state.SetLabel(state.range(0) == 0 ? "--gi baked" : "--gi direct+baked");
}

// Doubles the path tracer's spp until its relMSE is at or below the Whitted render's, then
// interpolates the time log-log between the last two spp (relMSE ~ 1/spp).
void BM_PathTracerToSameError(benchmark::State& state) {
    const Fixture& f = fixture();
    const whitted::WhittedRenderer renderer(f.scene, f.bake);
    const whitted::WhittedOptions options = whitted_options(static_cast<int>(state.range(0)));
    const whitted::WhittedResult w = renderer.render_with_stats(options);
    const double target = whitted::compare_images(w.image, f.reference).relmse;
    const whitted::SceneGeometry geometry(f.scene);
    double seconds = 0, spp_needed = 0;
    for (auto _ : state) {
        double previous_seconds = 0, previous_relmse = 0;
        for (int spp = 4; spp <= 4096; spp *= 2) {
            whitted::RenderOptions p;
            p.samples_per_pixel = spp;
            p.seed = 7;
            const whitted::PathTraceResult r = whitted::path_trace_with_stats(geometry, p);
            const double relmse = whitted::compare_images(r.image, f.reference).relmse;
            if (relmse <= target) {
                const double slope = previous_relmse > 0
                                         ? std::log(r.stats.seconds / previous_seconds) /
                                               std::log(relmse / previous_relmse)
                                         : -1.0;
                seconds =
                    previous_relmse > 0
                        ? previous_seconds * std::exp(slope * std::log(target / previous_relmse))
                        : r.stats.seconds;
                spp_needed = spp;
                break;
            }
            previous_seconds = r.stats.seconds;
            previous_relmse = relmse;
        }
    }
    state.counters["whitted_s"] = w.stats.seconds;
    state.counters["whitted_relMSE"] = target;
    state.counters["path_s_same_relMSE"] = seconds;
    state.counters["path_spp_reached"] = spp_needed;
    state.counters["speedup"] = seconds > 0 ? seconds / w.stats.seconds : 0.0;
    state.SetLabel(state.range(0) == 0 ? "--gi baked" : "--gi direct+baked");
}

BENCHMARK(BM_WhittedOnBake)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PathTracerToSameError)
    ->Arg(0)
    ->Arg(1)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
