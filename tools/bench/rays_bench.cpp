// Embree's raw speed through radiosity::RayScene on the Cornell box, with incoherent rays like
// a path tracer's: closest-hit rays leave random surface points in cosine-distributed
// directions, shadow rays join random surface points to random points on the lamp. Single-ray
// (rtcIntersect1 / rtcOccluded1) and 8- and 16-wide packet queries, on one thread and on all
// cores.
#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <vector>

#include "mesh/random.h"
#include "mesh/sampling.h"
#include "tests/whitted/scene_fixtures.h"
#include "whitted/scene_geometry.h"

namespace {

using namespace radbake;

constexpr std::size_t k_rays = 1 << 18;
constexpr std::size_t k_chunk = 1024;

struct Fixture {
    mesh::Scene scene = test::cornell_box();
    whitted::SceneGeometry geometry{scene};
    std::vector<radiosity::Ray> bounce_rays;
    std::vector<radiosity::Ray> shadow_rays;

    Fixture() {
        // Surface points uniform by area over every triangle.
        struct Tri {
            Point3 a, b, c;
            Vec3 n;
        };
        std::vector<Tri> tris;
        std::vector<double> cdf;
        double total = 0.0;
        for (const mesh::TriangleMesh& m : scene.meshes) {
            for (const auto& t : m.triangles) {
                Tri tri{m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], Vec3::Zero()};
                const Vec3 cross = (tri.b - tri.a).cross(tri.c - tri.a);
                tri.n = cross.normalized();
                total += 0.5 * cross.norm();
                tris.push_back(tri);
                cdf.push_back(total);
            }
        }
        Rng rng(42);
        auto point = [&](Vec3& normal) {
            const double u = rng.uniform_double() * total;
            const std::size_t i =
                static_cast<std::size_t>(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
            const Tri& t = tris[std::min(i, tris.size() - 1)];
            const auto b = sample_triangle(Vec2(rng.uniform(), rng.uniform()));
            normal = t.n;
            return Point3(b[0] * t.a + b[1] * t.b + b[2] * t.c);
        };
        for (std::size_t i = 0; i < k_rays; ++i) {
            Vec3 n;
            const Point3 p = point(n);
            const Vec3 d = Frame::from_normal(n).to_world(
                sample_cosine_hemisphere(Vec2(rng.uniform(), rng.uniform())));
            bounce_rays.push_back({radiosity::offset_ray_origin(p, n), d});
            const auto light = geometry.sample_light(p, Vec2(rng.uniform(), rng.uniform()));
            radiosity::Ray s;
            s.origin = radiosity::offset_ray_origin(p, n);
            s.direction = (light ? light->position : Point3(278, 548, 280)) - s.origin;
            s.t_far = 0.999f;
            shadow_rays.push_back(s);
        }
    }
};

const Fixture& fixture() {
    static const Fixture f;
    return f;
}

template <class Body>
void run(benchmark::State& state, bool parallel, Body body) {
    for (auto _ : state) {
        if (parallel) {
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(0, k_rays, k_chunk),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    radiosity::prepare_thread_for_rays();
                    body(r.begin(), r.end());
                },
                tbb::simple_partitioner());
        } else {
            radiosity::prepare_thread_for_rays();
            body(0, k_rays);
        }
    }
    state.counters["rays/s"] =
        benchmark::Counter(static_cast<double>(k_rays) * static_cast<double>(state.iterations()),
                           benchmark::Counter::kIsRate);
}

void BM_ClosestSingleRays(benchmark::State& state) {
    const Fixture& f = fixture();
    run(state, state.range(0) != 0, [&](std::size_t begin, std::size_t end) {
        std::uint32_t hits = 0;
        for (std::size_t i = begin; i < end; ++i)
            hits += f.geometry.rays().intersect(f.bounce_rays[i]).valid();
        benchmark::DoNotOptimize(hits);
    });
}

template <radiosity::RayScene::PacketWidth width>
void BM_ClosestPackets(benchmark::State& state) {
    const Fixture& f = fixture();
    run(state, state.range(0) != 0, [&](std::size_t begin, std::size_t end) {
        std::vector<radiosity::Hit> hits(k_chunk);
        for (std::size_t i = begin; i < end; i += k_chunk) {
            const std::size_t n = std::min(k_chunk, end - i);
            f.geometry.rays().intersect(std::span(f.bounce_rays).subspan(i, n),
                                        std::span(hits).first(n), false, width);
        }
        benchmark::DoNotOptimize(hits.data());
    });
}

void BM_ShadowSingleRays(benchmark::State& state) {
    const Fixture& f = fixture();
    run(state, state.range(0) != 0, [&](std::size_t begin, std::size_t end) {
        std::uint32_t blocked = 0;
        for (std::size_t i = begin; i < end; ++i)
            blocked += f.geometry.rays().occluded(f.shadow_rays[i]);
        benchmark::DoNotOptimize(blocked);
    });
}

template <radiosity::RayScene::PacketWidth width>
void BM_ShadowPackets(benchmark::State& state) {
    const Fixture& f = fixture();
    run(state, state.range(0) != 0, [&](std::size_t begin, std::size_t end) {
        std::vector<std::uint8_t> blocked(k_chunk);
        for (std::size_t i = begin; i < end; i += k_chunk) {
            const std::size_t n = std::min(k_chunk, end - i);
            f.geometry.rays().occluded(std::span(f.shadow_rays).subspan(i, n),
                                       std::span(blocked).first(n), false, width);
        }
        benchmark::DoNotOptimize(blocked.data());
    });
}

constexpr auto k_eight = radiosity::RayScene::PacketWidth::eight;
constexpr auto k_sixteen = radiosity::RayScene::PacketWidth::sixteen;

// Argument: 0 runs on the calling thread only, 1 on all cores (TBB).
BENCHMARK(BM_ClosestSingleRays)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ClosestPackets, k_eight)
    ->Name("BM_ClosestPackets8")
    ->Arg(0)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ClosestPackets, k_sixteen)
    ->Name("BM_ClosestPackets16")
    ->Arg(0)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShadowSingleRays)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ShadowPackets, k_eight)
    ->Name("BM_ShadowPackets8")
    ->Arg(0)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ShadowPackets, k_sixteen)
    ->Name("BM_ShadowPackets16")
    ->Arg(0)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
