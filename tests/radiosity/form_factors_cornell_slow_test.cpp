// The estimators on the real Cornell box (data/cornell-box, cut by make_patches): the analytic
// emitter estimator against plain gathering rays, and the energy bookkeeping of an open scene.
#include <gtest/gtest.h>

#include <map>

#include "mesh/patches.h"
#include "mesh/scene_loader.h"
#include "radiosity/form_factors.h"
#include "radiosity/solvers.h"

namespace radbake::radiosity {
namespace {

struct Cornell {
    mesh::Scene scene = mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json");
    mesh::PatchMesh patches = [this] {
        mesh::PatchOptions o;
        o.target_count = 1000;
        return mesh::make_patches(scene, o);
    }();
};

/// Area-weighted mean front radiosity of each scene object.
std::map<std::uint32_t, Eigen::Array3d> object_means(const mesh::PatchMesh& p,
                                                     const RadiositySolution& s) {
    std::map<std::uint32_t, Eigen::Array3d> sum;
    std::map<std::uint32_t, double> area;
    for (std::size_t i = 0; i < p.patches.size(); ++i) {
        const mesh::Patch& patch = p.patches[i];
        auto it = sum.try_emplace(patch.object, Eigen::Array3d::Zero()).first;
        it->second += patch.area * s.radiosity[2 * i].cast<double>();
        area[patch.object] += patch.area;
    }
    for (auto& [object, value] : sum) value /= area[object];
    return sum;
}

// Per wall and block, the bake with analytic emitters (defaults) and one with gathering rays
// only (8192 per side, about 0.3% noise per wall mean) agree within 1% per channel.
TEST(FormFactorsCornell, AnalyticEmittersAgreeWithPlainRaysPerWall) {
    const Cornell c;
    ASSERT_GT(c.patches.patches.size(), 900u);
    const FormFactors analytic = compute_form_factors(c.scene, c.patches, FormFactorOptions{});
    FormFactorOptions rays;
    rays.rays_per_patch = 8192;
    rays.analytic_emitters = false;
    const FormFactors plain = compute_form_factors(c.scene, c.patches, rays);
    EXPECT_GT(analytic.stats().shadow_rays, 0u);
    EXPECT_EQ(plain.stats().shadow_rays, 0u);
    const auto a = object_means(c.patches, solve(c.patches, analytic, SolverOptions{}));
    const auto b = object_means(c.patches, solve(c.patches, plain, SolverOptions{}));
    ASSERT_EQ(a.size(), 8u);  // five walls, the lamp, two blocks
    for (const auto& [object, mean] : a) {
        for (int ch = 0; ch < 3; ++ch) {
            EXPECT_NEAR(mean[ch], b.at(object)[ch], 0.01 * b.at(object)[ch])
                << c.scene.meshes[object].name << " channel " << ch;
        }
    }
}

// The box is open at the front: a good part of the light escapes, the balance closes, the
// accounted escape matches the lost rays' share, and the ceiling gets no direct light (the lamp
// hangs below it, facing down).
TEST(FormFactorsCornell, EnergyBalanceAndDirectLight) {
    const Cornell c;
    const FormFactors ff = compute_form_factors(c.scene, c.patches, FormFactorOptions{});
    const RadiositySolution s = solve(c.patches, ff, SolverOptions{});
    EXPECT_TRUE(s.converged);
    for (std::size_t ch = 0; ch < 3; ++ch) {
        const EnergyBalance& e = s.energy;
        // The balance holds by construction (escaped is from the column sums of the same F);
        // the independent check is the escape estimated row by row from the rays that left.
        EXPECT_NEAR(e.absorbed[ch] + e.escaped[ch], e.emitted[ch], 1e-3 * e.emitted[ch]);
        EXPECT_GT(e.escaped_rays[ch], 0.2 * e.emitted[ch]);
        EXPECT_NEAR(e.escaped_rays[ch], e.escaped[ch], 0.01 * e.escaped[ch]);
    }
    std::size_t ceiling = c.scene.meshes.size();
    for (std::size_t m = 0; m < c.scene.meshes.size(); ++m) {
        if (c.scene.meshes[m].name.find("ceiling") != std::string::npos) ceiling = m;
    }
    ASSERT_LT(ceiling, c.scene.meshes.size());
    double ceiling_indirect = 0.0;
    for (std::size_t i = 0; i < c.patches.patches.size(); ++i) {
        if (c.patches.patches[i].object != ceiling) continue;
        EXPECT_EQ(s.direct[2 * i][0], 0.0f);
        ceiling_indirect += s.radiosity[2 * i][0];
    }
    EXPECT_GT(ceiling_indirect, 0.0);
}

}  // namespace
}  // namespace radbake::radiosity
