#include <gtest/gtest.h>

#include <cmath>

#include "radiosity/form_factors.h"
#include "radiosity/solvers.h"
#include "tests/radiosity/form_factors_test_scenes.h"

namespace radbake::radiosity {
namespace {

using testing::PatchBuilder;
using testing::SpecularScene;

/// An open box (no lid) with a lamp hanging in it, a mirror sphere and a glass sphere.
struct OpenScene {
    PatchBuilder b;
    SpecularScene s;

    explicit OpenScene(bool specular) {
        const Rgb white(0.8f, 0.7f, 0.6f), red(0.6f, 0.1f, 0.05f);
        b.quad({0, 0, 0}, {0, 0, 2}, {2, 0, 2}, {2, 0, 0}, 6, white);  // floor, +y
        b.quad({0, 0, 2}, {0, 2, 2}, {2, 2, 2}, {2, 0, 2}, 6, white);  // back, -z
        b.quad({0, 0, 0}, {0, 2, 0}, {0, 2, 2}, {0, 0, 2}, 6, red);    // x = 0, +x
        b.quad({2, 0, 0}, {2, 0, 2}, {2, 2, 2}, {2, 2, 0}, 6, white);  // x = 2, -x
        b.quad({0.7f, 1.5f, 0.7f}, {1.3f, 1.5f, 0.7f}, {1.3f, 1.5f, 1.3f}, {0.7f, 1.5f, 1.3f}, 2,
               Rgb::Constant(0.5f), Rgb(20, 15, 10));  // lamp facing down
        if (!specular) return;
        s.sphere({0.6f, 0.4f, 1.3f}, 0.35f,
                 s.material(mesh::MaterialType::mirror, Rgb(0.9f, 0.8f, 0.6f)));
        s.sphere({1.4f, 0.4f, 0.9f}, 0.35f,
                 s.material(mesh::MaterialType::dielectric, Rgb::Ones()));
    }
};

double relative(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

// Emitted power = absorbed by diffuse sides + power no side receives, within 0.1%, for every
// solver, with mirrors and glass in the scene.
TEST(Energy, EmittedEqualsAbsorbedPlusEscapedForEverySolver) {
    const OpenScene scene(true);
    FormFactorOptions o;
    o.rays_per_patch = 256;
    const FormFactors ff = compute_form_factors(scene.s.scene, scene.b.mesh, o);
    EXPECT_GT(ff.stats().specular_energy_fraction, 0.01);
    for (const SolverMethod m :
         {SolverMethod::jacobi, SolverMethod::gauss_seidel, SolverMethod::progressive}) {
        SolverOptions so;
        so.method = m;
        const RadiositySolution s = solve(scene.b.mesh, ff, so);
        const EnergyBalance& e = s.energy;
        for (std::size_t c = 0; c < 3; ++c) {
            EXPECT_GT(e.escaped[c], 0.05 * e.emitted[c]);  // an open box loses a good part
            EXPECT_NEAR(e.absorbed[c] + e.escaped[c], e.emitted[c], 1e-3 * e.emitted[c])
                << solver_method_name(m) << " channel " << c;
        }
    }
}

// In a closed box nothing escapes: no ray is lost, and the accounted escape (column sums of F,
// whose relative error is about 1 / sqrt(rays per patch) per column) stays within Monte Carlo
// error of zero.
TEST(Energy, ClosedBoxAbsorbsEverythingItEmits) {
    PatchBuilder b;
    b.box_inward({0, 0, 0}, {1, 1, 1}, 5, Rgb(0.7f, 0.5f, 0.3f));
    b.quad({0.4f, 0.99f, 0.4f}, {0.6f, 0.99f, 0.4f}, {0.6f, 0.99f, 0.6f}, {0.4f, 0.99f, 0.6f}, 1,
           Rgb::Constant(0.5f), Rgb(10, 10, 10));
    FormFactorOptions o;
    o.rays_per_patch = 4096;
    const FormFactors ff = compute_form_factors(mesh::Scene{}, b.mesh, o);
    const RadiositySolution s = solve(b.mesh, ff, SolverOptions{});
    for (std::size_t c = 0; c < 3; ++c) {
        EXPECT_NEAR(s.energy.absorbed[c], s.energy.emitted[c], 5e-3 * s.energy.emitted[c]);
        EXPECT_NEAR(s.energy.escaped[c], 0.0, 5e-3 * s.energy.emitted[c]);
        EXPECT_EQ(s.energy.escaped_rays[c], 0.0);
    }
}

// The escape the system accounts for (column sums of F) and the lost rays' share (row by row)
// estimate the same power; without mirrors (which absorb) they agree within Monte Carlo error.
TEST(Energy, AccountedEscapeMatchesTheLostRaysShare) {
    const OpenScene scene(false);
    FormFactorOptions o;
    o.rays_per_patch = 1024;
    const FormFactors ff = compute_form_factors(scene.s.scene, scene.b.mesh, o);
    const RadiositySolution s = solve(scene.b.mesh, ff, SolverOptions{});
    for (std::size_t c = 0; c < 3; ++c) {
        EXPECT_LT(relative(s.energy.escaped_rays[c], s.energy.escaped[c]), 0.02) << "channel " << c;
    }
}

}  // namespace
}  // namespace radbake::radiosity
