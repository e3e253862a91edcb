// Contact resolution (mesh/contacts.h) alone, on the diffuse triangles of a scene: the 3 x 2
// office floor by default, or the scene in RADBAKE_BENCH_SCENE (for instance the floor
// tessellated to a million triangles by scripts/make-floor.py --target-triangles 1000000).
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "mesh/contacts.h"
#include "mesh/repair.h"
#include "mesh/scene_loader.h"

namespace {

using namespace radbake;

const mesh::Scene& scene() {
    static const mesh::Scene s = mesh::load_scene(
        std::getenv("RADBAKE_BENCH_SCENE") ? std::getenv("RADBAKE_BENCH_SCENE")
                                           : RADBAKE_DATA_DIR "/scenes/floor-3x2/scene.json");
    return s;
}

/// Every mesh, repaired as make_patches repairs it (duplicate points merged), as one contact
/// surface; only the contacts are timed.
std::vector<mesh::ContactSurface> surfaces() {
    std::vector<mesh::ContactSurface> out;
    for (std::size_t i = 0; i < scene().meshes.size(); ++i) {
        mesh::RepairedMesh m = mesh::repair_mesh(scene().meshes[i]);
        mesh::ContactSurface s;
        s.object = static_cast<std::uint32_t>(i);
        s.positions = std::move(m.mesh.positions);
        s.triangles = std::move(m.mesh.triangles);
        s.face_material = std::move(m.mesh.face_material);
        s.source_face = std::move(m.source_face);
        out.push_back(std::move(s));
    }
    return out;
}

void BM_ResolveContacts(benchmark::State& state) {
    const std::vector<mesh::ContactSurface> input = surfaces();
    mesh::ContactReport report;
    for (auto _ : state) {
        state.PauseTiming();
        std::vector<mesh::ContactSurface> s = input;
        state.ResumeTiming();
        report = mesh::resolve_contacts(s);
        benchmark::DoNotOptimize(s.data());
        state.PauseTiming();
        const auto area = [](const std::vector<mesh::ContactSurface>& v) {
            double a = 0;
            for (const auto& x : v)
                for (const auto& t : x.triangles)
                    a += 0.5 * double((x.positions[t[1]] - x.positions[t[0]])
                                          .cross(x.positions[t[2]] - x.positions[t[0]])
                                          .norm());
            return a;
        };
        state.counters["in"] = area(input);
        state.counters["out_plus_hidden"] = area(s) + report.hidden_area;
        state.ResumeTiming();
    }
    state.counters["triangles"] = double(scene().triangle_count());
    state.counters["pairs"] = double(report.candidate_pairs);
    state.counters["split"] = double(report.faces_split);
    state.counters["hidden"] = double(report.hidden_faces);
    state.counters["hidden_area"] = report.hidden_area;
}

}  // namespace

BENCHMARK(BM_ResolveContacts)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
