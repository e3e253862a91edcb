#include "radiosity/solvers.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mesh/errors.h"
#include "tests/radiosity/form_factors_test_scenes.h"

namespace radbake::radiosity {
namespace {

using testing::PatchBuilder;

/// A small open room: floor, back wall, two side walls and a ceiling with a lamp below it, an
/// open front, and a block on the floor (occlusion). Coloured walls so channels differ.
PatchBuilder open_room() {
    PatchBuilder b;
    const Rgb white(0.8f, 0.7f, 0.65f), red(0.6f, 0.05f, 0.05f), green(0.1f, 0.4f, 0.08f);
    // Room [0,2] x [0,2] x [0,2], open at z = 0 (fronts face inward).
    b.quad({0, 0, 0}, {0, 0, 2}, {2, 0, 2}, {2, 0, 0}, 6, white);  // floor, +y
    b.quad({0, 2, 0}, {2, 2, 0}, {2, 2, 2}, {0, 2, 2}, 6, white);  // ceiling, -y
    b.quad({0, 0, 2}, {0, 2, 2}, {2, 2, 2}, {2, 0, 2}, 6, white);  // back, -z
    b.quad({0, 0, 0}, {0, 2, 0}, {0, 2, 2}, {0, 0, 2}, 6, red);    // x = 0, +x
    b.quad({2, 0, 0}, {2, 0, 2}, {2, 2, 2}, {2, 2, 0}, 6, green);  // x = 2, -x
    // Lamp just below the ceiling, facing down.
    b.quad({0.7f, 1.99f, 0.7f}, {1.3f, 1.99f, 0.7f}, {1.3f, 1.99f, 1.3f}, {0.7f, 1.99f, 1.3f}, 2,
           Rgb::Constant(0.7f), Rgb(12, 10, 8));
    // Block: top and four sides, fronts facing out.
    const float x0 = 0.5f, x1 = 1.0f, z0 = 0.9f, z1 = 1.5f, h = 0.7f;
    b.quad({x0, h, z0}, {x0, h, z1}, {x1, h, z1}, {x1, h, z0}, 2, white);  // top, +y
    b.quad({x0, 0, z0}, {x1, 0, z0}, {x1, h, z0}, {x0, h, z0}, 2, white);  // -z
    b.quad({x0, 0, z1}, {x0, h, z1}, {x1, h, z1}, {x1, 0, z1}, 2, white);  // +z
    b.quad({x0, 0, z0}, {x0, h, z0}, {x0, h, z1}, {x0, 0, z1}, 2, white);  // -x
    b.quad({x1, 0, z0}, {x1, 0, z1}, {x1, h, z1}, {x1, h, z0}, 2, white);  // +x
    return b;
}

FormFactors form_factors_of(const PatchBuilder& b, int rays, bool analytic = true) {
    FormFactorOptions o;
    o.rays_per_patch = rays;
    o.analytic_emitters = analytic;
    return compute_form_factors(mesh::Scene{}, b.mesh, o);
}

SolverOptions method(SolverMethod m, double tolerance = 1e-4) {
    SolverOptions o;
    o.method = m;
    o.tolerance = tolerance;
    return o;
}

// DESIGN.md: a closed enclosure with uniform rho and E has B = E / (1 - rho) everywhere. With
// every patch emitting, the whole matrix comes from the analytic emitter estimator; without it,
// from rays. Both, with all three solvers.
TEST(Solvers, FurnaceBoxGivesEOverOneMinusRhoOnEveryPatch) {
    PatchBuilder b;
    const Rgb rho(0.3f, 0.5f, 0.8f), e(1.0f, 2.0f, 0.5f);
    b.box_inward({0, 0, 0}, {1, 1.5f, 0.8f}, 4, rho, e);
    const Rgb expected = e / (1.0f - rho);
    for (const bool analytic : {true, false}) {
        const FormFactors ff = form_factors_of(b, 256, analytic);
        for (const SolverMethod m :
             {SolverMethod::jacobi, SolverMethod::gauss_seidel, SolverMethod::progressive}) {
            const RadiositySolution s = solve(b.mesh, ff, method(m));
            EXPECT_TRUE(s.converged);
            for (std::size_t i = 0; i < b.mesh.patches.size(); ++i) {
                for (int c = 0; c < 3; ++c) {
                    EXPECT_NEAR(s.radiosity[2 * i][c], expected[c], 0.005 * expected[c])
                        << "patch " << i << " channel " << c << " analytic " << analytic
                        << " method " << solver_method_name(m);
                }
                EXPECT_EQ(s.radiosity[2 * i + 1][0], 0.0f);  // outside: no light, no emission
            }
        }
    }
}

// DESIGN.md: inside a closed sphere of area A and uniform rho, a source of power Phi gives the
// indirect irradiance rho Phi / (A (1 - rho)) at every point of the wall.
TEST(Solvers, IntegratingSphereIndirectIrradianceIsUniform) {
    PatchBuilder b;
    const Rgb rho(0.6f, 0.4f, 0.75f);
    b.sphere_inward({0, 0, 0}, 1.0f, 8, rho);
    b.mesh.patches[17].emittance = Rgb(50, 40, 30);
    const FormFactors ff = form_factors_of(b, 256);
    const RadiositySolution s = solve(b.mesh, ff, method(SolverMethod::gauss_seidel, 1e-6));
    const double area = b.area_of(0, b.mesh.patches.size());
    const Rgb phi = b.mesh.patches[17].emittance * b.mesh.patches[17].area;
    double worst = 0.0;
    for (std::size_t i = 0; i < b.mesh.patches.size(); ++i) {
        const Rgb e = b.mesh.patches[i].emittance;
        for (int c = 0; c < 3; ++c) {
            const double expected = rho[c] * phi[c] / (area * (1.0 - rho[c]));
            const double indirect = s.radiosity[2 * i][c] - e[c] - s.direct[2 * i][c];
            const double irradiance = indirect / rho[c];
            worst = std::max(worst, std::fabs(irradiance / expected - 1.0));
            EXPECT_NEAR(irradiance, expected, 0.02 * expected) << "patch " << i << " channel " << c;
        }
        EXPECT_EQ(s.radiosity[2 * i + 1][0], 0.0f);
    }
    RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(Solvers, AllThreeMethodsAgreeWithinTheTolerance) {
    const PatchBuilder b = open_room();
    const FormFactors ff = form_factors_of(b, 256);
    const RadiositySolution gs = solve(b.mesh, ff, method(SolverMethod::gauss_seidel));
    const RadiositySolution jac = solve(b.mesh, ff, method(SolverMethod::jacobi));
    const RadiositySolution pr = solve(b.mesh, ff, method(SolverMethod::progressive));
    for (const RadiositySolution* s : {&gs, &jac, &pr}) {
        EXPECT_TRUE(s->converged);
        EXPECT_LE(s->final_residual, 1e-4);
        ASSERT_FALSE(s->history.empty());
        EXPECT_LE(s->history.back().residual[0], 1e-4);
    }
    EXPECT_LT(gs.iterations, jac.iterations);
    // The error e solves (I - rho F) e = r, so |e| <= |r| / (1 - rho_max): power-weighted L1
    // differences stay below 2 tolerance / (1 - 0.8) = 1e-3 of the total.
    for (const RadiositySolution* s : {&jac, &pr}) {
        for (int c = 0; c < 3; ++c) {
            double diff = 0.0, total = 0.0;
            for (std::size_t u = 0; u < gs.radiosity.size(); ++u) {
                const double a = ff.area(u);
                diff += a * std::fabs(s->radiosity[u][c] - gs.radiosity[u][c]);
                total += a * gs.radiosity[u][c];
            }
            EXPECT_LE(diff / total, 1e-3) << "channel " << c;
        }
    }
}

TEST(Solvers, ResidualHistoryFallsAndIsTimed) {
    const PatchBuilder b = open_room();
    const FormFactors ff = form_factors_of(b, 128);
    for (const SolverMethod m : {SolverMethod::jacobi, SolverMethod::gauss_seidel}) {
        const RadiositySolution s = solve(b.mesh, ff, method(m, 1e-6));
        ASSERT_GE(s.history.size(), 3u);
        for (std::size_t k = 1; k < s.history.size(); ++k) {
            EXPECT_EQ(s.history[k].iteration, s.history[k - 1].iteration + 1);
            EXPECT_GE(s.history[k].seconds, s.history[k - 1].seconds);
            for (int c = 0; c < 3; ++c) {
                EXPECT_LT(s.history[k].residual[c], s.history[k - 1].residual[c]);
            }
        }
        // The first sample is the residual of the start B = E, computed here from F by hand:
        // sum_u A_u rho_u |(F E)_u| / sum_u A_u E_u per channel (F, rho and E are >= 0).
        const std::vector<Rgb> e = unknown_emittance(b.mesh), rho = unknown_reflectance(b.mesh);
        for (int c = 0; c < 3; ++c) {
            double residual = 0.0, emitted = 0.0;
            for (std::size_t u = 0; u < ff.unknowns(); ++u) {
                double h = 0.0;
                for (std::size_t v = 0; v < ff.unknowns(); ++v) {
                    if (e[v][c] > 0.0f) h += double(ff.at(u, v)[c]) * e[v][c];
                }
                residual += double(ff.area(u)) * rho[u][c] * h;
                emitted += double(ff.area(u)) * e[u][c];
            }
            EXPECT_NEAR(s.history.front().residual[static_cast<std::size_t>(c)], residual / emitted,
                        1e-6 * residual / emitted)
                << solver_method_name(m) << " channel " << c;
            EXPECT_GT(residual / emitted, 0.1);  // the lamp lights the room: far from solved
        }
    }
    // Stopping early is reported, not hidden.
    SolverOptions few = method(SolverMethod::jacobi, 1e-8);
    few.max_iterations = 3;
    const RadiositySolution s = solve(b.mesh, ff, few);
    EXPECT_FALSE(s.converged);
    EXPECT_EQ(s.iterations, 3);
    EXPECT_GT(s.final_residual, 1e-8);
}

// Progressive refinement's intermediate results carry the ambient term: in a furnace box the
// ambient estimate is exact before the first shot, while the shot radiosity alone is E.
TEST(Solvers, ProgressiveIntermediateResultsIncludeTheAmbientTerm) {
    PatchBuilder b;
    const Rgb rho = Rgb::Constant(0.6f), e = Rgb::Constant(1.0f);
    b.box_inward({0, 0, 0}, {1, 1, 1}, 3, rho, e);
    const std::size_t n = b.mesh.patches.size();
    const FormFactors ff = form_factors_of(b, 256);
    SolverOptions o = method(SolverMethod::progressive);
    std::vector<int> seen;
    std::vector<Rgb> first;
    o.intermediate = [&](int it, std::span<const Rgb> shown) {
        seen.push_back(it);
        if (it == 0) first.assign(shown.begin(), shown.end());
    };
    const RadiositySolution s = solve(b.mesh, ff, o);
    ASSERT_EQ(seen.size(), s.history.size());
    ASSERT_EQ(first.size(), 2 * n);
    for (std::size_t i = 0; i < n; ++i) {
        EXPECT_NEAR(first[2 * i][0], 2.5f, 0.005f * 2.5f) << "patch " << i;
        EXPECT_EQ(first[2 * i + 1][0], 0.0f);  // the outside gathers nothing, gets no ambient
        EXPECT_NEAR(s.radiosity[2 * i][0], 2.5f, 0.005f * 2.5f);
    }
}

TEST(Solvers, SquareLitFromItsFrontHasABlackBack) {
    PatchBuilder b;
    b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 3, Rgb::Constant(0.7f));  // front +z
    const std::size_t receivers = b.next();
    b.quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, 1, Rgb::Constant(0.5f), Rgb::Ones());
    const FormFactors ff = form_factors_of(b, 256);
    const RadiositySolution s = solve(b.mesh, ff, method(SolverMethod::gauss_seidel));
    for (std::size_t i = 0; i < receivers; ++i) {
        EXPECT_GT(s.radiosity[2 * i][0], 0.05f);
        EXPECT_GT(s.direct[2 * i][0], 0.05f);
        EXPECT_TRUE((s.radiosity[2 * i + 1] == 0.0f).all()) << "back of patch " << i;
    }
    // The emitter's back side emits nothing and sees nothing.
    for (std::size_t i = receivers; i < b.mesh.patches.size(); ++i) {
        EXPECT_TRUE((s.radiosity[2 * i + 1] == 0.0f).all());
    }
}

// Two closed rooms side by side, separated by a double wall 1e-3 thick: all light stays in the
// lit room, whether it travels by rays or by the emitter's shadow rays.
TEST(Solvers, ThinDoubleWallLeaksNoLightIntoTheClosedRoomBehindIt) {
    PatchBuilder b;
    const Rgb rho = Rgb::Constant(0.8f);
    b.box_inward({0, 0, 0}, {1, 1, 1}, 4, rho);
    b.quad({0.3f, 0.99f, 0.3f}, {0.7f, 0.99f, 0.3f}, {0.7f, 0.99f, 0.7f}, {0.3f, 0.99f, 0.7f}, 2,
           rho, Rgb::Constant(10));
    const std::size_t dark = b.next();
    b.box_inward({1.001f, 0, 0}, {2.001f, 1, 1}, 4, rho);
    const FormFactors ff = form_factors_of(b, 512);
    const RadiositySolution s = solve(b.mesh, ff, method(SolverMethod::gauss_seidel));
    EXPECT_GT(s.radiosity[0][0], 0.1f);
    for (std::size_t i = dark; i < b.mesh.patches.size(); ++i) {
        EXPECT_TRUE((s.radiosity[2 * i] == 0.0f).all()) << "patch " << i;
    }
}

// Two patches facing each other with a hand-made F (scalar entries split in two to check that
// duplicates are summed, and an RGB entry): B_0 = E / (1 - rho_0 rho_1 F_01 F_10), per channel.
TEST(Solvers, HandMadeTwoPatchSystemMatchesItsClosedForm) {
    PatchBuilder b;
    b.triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, Rgb(0.8f, 0.5f, 0.3f), Rgb(2, 3, 4));  // front +z
    b.triangle({0, 0, 1}, {0, 1, 1}, {1, 0, 1}, Rgb(0.6f, 0.7f, 0.9f));                // front -z
    const float f01 = 0.3f, f10 = 0.3f;
    const Rgb via_mirror(0.1f, 0.05f, 0.0f);  // extra 1 <- 0 exchange through a "mirror"
    std::vector<FormFactorEntry> entries{{0, 2, 0.5f * f01}, {2, 0, f10}, {0, 2, 0.5f * f01}};
    std::vector<RgbFormFactorEntry> rgb{{2, 0, via_mirror}};
    const std::vector<float> area{0.5f, 0.5f, 0.5f, 0.5f};
    const FormFactors ff(4, entries, rgb, area, {0.7f, 1.0f, 0.6f, 1.0f});
    EXPECT_EQ(ff.columns(0).size(), 1u);
    EXPECT_FLOAT_EQ(ff.at(0, 2)[0], f01);
    EXPECT_FLOAT_EQ(ff.at(2, 0)[1], f10 + via_mirror[1]);
    for (const SolverMethod m :
         {SolverMethod::jacobi, SolverMethod::gauss_seidel, SolverMethod::progressive}) {
        const RadiositySolution s = solve(b.mesh, ff, method(m, 1e-7));
        for (int c = 0; c < 3; ++c) {
            const double rho0 = b.mesh.patches[0].reflectance[c];
            const double rho1 = b.mesh.patches[1].reflectance[c];
            const double e = b.mesh.patches[0].emittance[c];
            const double f_back = f10 + via_mirror[c];
            const double b0 = e / (1.0 - rho0 * rho1 * f01 * f_back);
            const double b1 = rho1 * f_back * b0;
            EXPECT_NEAR(s.radiosity[0][c], b0, 1e-5 * b0) << solver_method_name(m);
            EXPECT_NEAR(s.radiosity[2][c], b1, 1e-5 * b0) << solver_method_name(m);
            // Direct light is the scalar exchange with the emitter only (not the mirror path).
            EXPECT_NEAR(s.direct[2][c], rho1 * f10 * e, 1e-6);
            EXPECT_EQ(s.radiosity[1][c], 0.0f);
            // Power balance of the hand-made system: what no row gathers escapes.
            EXPECT_NEAR(s.energy.absorbed[c] + s.energy.escaped[c], s.energy.emitted[c],
                        1e-5 * s.energy.emitted[c]);
            EXPECT_NEAR(s.energy.escaped_rays[c],
                        0.5 * (0.7 * s.radiosity[0][c] + 0.6 * s.radiosity[2][c]), 1e-6);
        }
    }
    EXPECT_THROW(FormFactors(4, {{0, 9, 0.1f}}, {}, area, {}), InputError);
}

TEST(Solvers, BadOptionsThrowInputError) {
    PatchBuilder b;
    b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 1, Rgb::Constant(0.5f));
    const FormFactors ff = form_factors_of(b, 16);
    SolverOptions o;
    o.tolerance = 0.0;
    EXPECT_THROW(solve(b.mesh, ff, o), InputError);
    o = {};
    o.max_iterations = 0;
    EXPECT_THROW(solve(b.mesh, ff, o), InputError);
    EXPECT_THROW(parse_solver_method("conjugate-gradient"), InputError);
    EXPECT_EQ(parse_solver_method("jacobi"), SolverMethod::jacobi);
    EXPECT_EQ(parse_solver_method("gauss-seidel"), SolverMethod::gauss_seidel);
    EXPECT_EQ(parse_solver_method("progressive"), SolverMethod::progressive);
    for (const SolverMethod m :
         {SolverMethod::jacobi, SolverMethod::gauss_seidel, SolverMethod::progressive}) {
        EXPECT_EQ(parse_solver_method(solver_method_name(m)), m);
    }
}

}  // namespace
}  // namespace radbake::radiosity
