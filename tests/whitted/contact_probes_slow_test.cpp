// Issue 10's probes where surfaces meet, against the path tracer: the dark room of the two rooms
// next to the divider's foot, where no light may leak under it.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "mesh/scene_loader.h"
#include "probes.h"
#include "radiosity/bake.h"
#include "radiosity/vertex_radiance.h"

namespace radbake {
namespace {

using probes::Probe;
using probes::SurfacePoint;

/// Bakes `scene` at default settings and returns, per probe, the baked and the path-traced
/// radiance at the surface point the probe's ray meets.
struct Measured {
    std::vector<Rgb> baked, traced;
};

Measured measure(const mesh::Scene& scene, const radiosity::Bake& bake,
                 const std::vector<Probe>& list, float distance, float footprint, int spp) {
    const std::vector<SurfacePoint> points =
        probes::locate_all(probes::PatchLocator(bake.patches), list);
    if (points.size() != list.size()) return {};
    Measured m;
    m.traced.resize(points.size());
    tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
        m.traced[i] = probes::path_traced_radiance(scene, points[i].position, points[i].normal,
                                                   distance, footprint, spp, 21 + i);
    });
    for (const SurfacePoint& s : points) {
        m.baked.push_back(radiosity::interpolate_radiance(bake.vertices, s.patch, 0, s.b1, s.b2));
    }
    return m;
}

TEST(ContactProbes, NoLightLeaksUnderTheDividerOfTheTwoRooms) {
    // The lamp hangs in the room at x < 0; the divider (x in [-0.02, 0.02]) stands on the floor
    // and against the back wall and the ceiling; the rooms are open at the front (z = 0) to
    // nothing, so the room at x > 0 gets no light at all. Probes on its floor, ceiling and back
    // wall within one patch size of the divider's faces, and the lit room's mean for scale.
    const mesh::Scene scene = mesh::load_scene(RADBAKE_DATA_DIR "/scenes/two-rooms/scene.json");
    const radiosity::Bake bake = radiosity::run_bake(scene, radiosity::BakeOptions{});
    const float d = 0.5f * bake.patches.max_edge;
    const float x = 0.02f + d;
    std::vector<Probe> list;
    for (const float z : {0.4f, 1.5f, 2.6f}) {
        list.push_back({"dark floor at z " + std::to_string(z), {x, 0.5f, z}, {0, -1, 0}});
        list.push_back({"dark ceiling at z " + std::to_string(z), {x, 2.0f, z}, {0, 1, 0}});
    }
    for (const float y : {0.4f, 1.25f, 2.1f}) {
        list.push_back({"dark back wall at y " + std::to_string(y), {x, y, 2.5f}, {0, 0, 1}});
    }
    const Measured m = measure(scene, bake, list, 0.05f, 0.01f, 4096);
    ASSERT_EQ(m.baked.size(), list.size());
    // The lit room's mean radiance over its floor (front sides, by area).
    double lit = 0, area = 0;
    for (std::size_t p = 0; p < bake.patches.patches.size(); ++p) {
        const mesh::Patch& patch = bake.patches.patches[p];
        if (patch.centroid.x() > -0.05f || patch.centroid.y() > 0.01f) continue;
        lit += double(patch.area) * luminance(bake.radiosity[2 * p]) / k_pi;
        area += patch.area;
    }
    ASSERT_GT(area, 0.0);
    lit /= area;
    ASSERT_GT(lit, 0.01);
    for (std::size_t i = 0; i < list.size(); ++i) {
        std::printf("%-28s bake %.3g  path %.3g  (lit floor %.3g)\n", list[i].where.c_str(),
                    luminance(m.baked[i]), luminance(m.traced[i]), lit);
        // Within 2% of the probe, or within 0.001 of the lit side's mean where near black.
        const float b = luminance(m.baked[i]), t = luminance(m.traced[i]);
        EXPECT_LE(std::fabs(b - t), std::max(0.02f * t, 0.001f * float(lit))) << list[i].where;
    }
}

}  // namespace
}  // namespace radbake
