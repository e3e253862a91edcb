#include <gtest/gtest.h>

#include <array>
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

/// Mean over triangle (a, b, c) of the form factor from its points (normal n) to the square
/// opening y = 1, 0 <= x, z <= 1: the triangle cut into 4^levels pieces, each taken at its
/// centroid. The opening is the polygon's exact, unoccluded form factor (Lambert's formula).
double opening_form_factor(const Point3& a, const Point3& b, const Point3& c, const Vec3& n,
                           int levels = 3) {
    if (levels == 0) {
        const Point3 x = (a + b + c) / 3.0f;
        return point_triangle_form_factor(x, n, {0, 1, 0}, {1, 1, 0}, {1, 1, 1}) +
               point_triangle_form_factor(x, n, {0, 1, 0}, {1, 1, 1}, {0, 1, 1});
    }
    const Point3 ab = (a + b) / 2.0f, bc = (b + c) / 2.0f, ca = (c + a) / 2.0f;
    return (opening_form_factor(a, ab, ca, n, levels - 1) +
            opening_form_factor(ab, b, bc, n, levels - 1) +
            opening_form_factor(ca, bc, c, n, levels - 1) +
            opening_form_factor(ab, bc, ca, n, levels - 1)) /
           4.0;
}

// The power that leaves an open box through its opening, computed independently of F's column
// sums: in a convex box (a unit cube without its lid, the lamp a tile of the floor) every inner
// point sees the whole opening, so the escape is sum_u B_u A_u F(u -> opening) with the
// opening's analytic form factor. Both the system's escape (column sums of F) and the lost
// rays' share agree with it within 2%.
TEST(Energy, EscapedMatchesTheOpeningsAnalyticFormFactor) {
    PatchBuilder b;
    const Rgb white(0.8f, 0.7f, 0.6f), red(0.6f, 0.1f, 0.05f);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            const float x0 = i / 3.0f, x1 = (i + 1) / 3.0f, z0 = j / 3.0f, z1 = (j + 1) / 3.0f;
            const bool lamp = i == 1 && j == 1;
            b.quad({x0, 0, z0}, {x0, 0, z1}, {x1, 0, z1}, {x1, 0, z0}, 2,
                   lamp ? Rgb::Constant(0.5f) : white, lamp ? Rgb(30, 20, 10) : Rgb::Zero());
        }
    }
    b.quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, 6, white);  // z = 1, -z
    b.quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, 6, red);    // x = 0, +x
    b.quad({1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}, 6, white);  // x = 1, -x
    b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 6, white);  // z = 0, +z
    FormFactorOptions o;
    o.rays_per_patch = 1024;
    const FormFactors ff = compute_form_factors(mesh::Scene{}, b.mesh, o);
    const RadiositySolution s = solve(b.mesh, ff, SolverOptions{});
    std::array<double, 3> analytic{};
    for (std::size_t i = 0; i < b.mesh.patches.size(); ++i) {
        const mesh::Patch& p = b.mesh.patches[i];
        const auto& v = b.mesh.positions;
        for (int side = 0; side < 2; ++side) {
            const Vec3 n = side == 0 ? p.normal : Vec3(-p.normal);
            const double f =
                opening_form_factor(v[p.vertices[0]], v[p.vertices[1]], v[p.vertices[2]], n);
            for (std::size_t c = 0; c < 3; ++c) {
                analytic[c] += s.radiosity[2 * i + side][c] * double(p.area) * f;
            }
        }
    }
    for (std::size_t c = 0; c < 3; ++c) {
        EXPECT_GT(analytic[c], 0.3 * s.energy.emitted[c]);  // a good part leaves
        EXPECT_NEAR(s.energy.escaped[c], analytic[c], 0.02 * analytic[c]) << "channel " << c;
        EXPECT_NEAR(s.energy.escaped_rays[c], analytic[c], 0.02 * analytic[c]) << "channel " << c;
        EXPECT_NEAR(s.energy.absorbed[c] + analytic[c], s.energy.emitted[c],
                    0.02 * s.energy.emitted[c])
            << "channel " << c;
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
