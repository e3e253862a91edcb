// The hierarchical bake of the Cornell box against the flat bake, surface by surface.
#include <gtest/gtest.h>

#include <map>

#include "mesh/scene_loader.h"
#include "radiosity/bake.h"

namespace radbake::radiosity {
namespace {

/// Area-weighted mean front radiosity per scene object.
std::map<std::uint32_t, Eigen::Array3d> per_object(const Bake& b) {
    std::map<std::uint32_t, Eigen::Array3d> sum;
    std::map<std::uint32_t, double> area;
    for (std::size_t i = 0; i < b.patches.patches.size(); ++i) {
        const mesh::Patch& p = b.patches.patches[i];
        sum.try_emplace(p.object, Eigen::Array3d::Zero());
        sum[p.object] += double(p.area) * b.radiosity[2 * i].cast<double>();
        area[p.object] += p.area;
    }
    for (auto& [o, s] : sum) s /= area[o];
    return sum;
}

// Surface by surface, the hierarchical bake's mean radiosity agrees with the flat bake's (each
// carries about 1% of Monte Carlo error; measured: within 2.4%), and its energy balance closes
// with the escaped power measured by rays independent of the links.
TEST(HierarchicalCornell, EverySurfaceAgreesWithTheFlatBakeAndEnergyCloses) {
    const mesh::Scene scene = mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json");
    BakeOptions flat;
    flat.method = BakeMethod::flat;
    BakeOptions hier;
    hier.method = BakeMethod::hierarchical;
    const Bake fb = run_bake(scene, flat), hb = run_bake(scene, hier);
    EXPECT_EQ(hb.stats.method, BakeMethod::hierarchical);
    const auto f = per_object(fb);
    const auto h = per_object(hb);
    for (const auto& [o, fv] : f) {
        const Eigen::Array3d hv = h.at(o);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(hv[c], fv[c], 0.03 * fv[c]) << scene.meshes[o].name << " channel " << c;
    }
    const EnergyBalance& e = hb.stats.energy;
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(e.absorbed[c] + e.escaped_rays[c], e.emitted[c], 0.02 * e.emitted[c])
            << "channel " << c;
    }
}

}  // namespace
}  // namespace radbake::radiosity
