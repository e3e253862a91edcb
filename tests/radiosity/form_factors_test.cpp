#include "radiosity/form_factors.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>

#include "mesh/errors.h"
#include "mesh/random.h"
#include "radiosity/area_form_factor.h"
#include "tests/radiosity/form_factors_test_scenes.h"

namespace radbake::radiosity {
namespace {

using testing::group_form_factor;
using testing::PatchBuilder;
using testing::SpecularScene;

const Rgb k_grey = Rgb::Constant(0.5f);

/// F between two groups from compute_form_factors' rows.
double ray_group(const FormFactors& ff, const mesh::PatchMesh& m,
                 std::pair<std::size_t, std::size_t> from, int from_side,
                 std::pair<std::size_t, std::size_t> to, int to_side) {
    return group_form_factor(
        m, from, from_side, to, to_side,
        [&](std::uint32_t i, std::uint32_t j) { return double(ff.at(i, j)[0]); });
}

double area_group(const mesh::PatchMesh& m, std::pair<std::size_t, std::size_t> from, int from_side,
                  std::pair<std::size_t, std::size_t> to, int to_side, int samples) {
    const AreaFormFactor estimate(m);
    AreaFormFactorOptions o;
    o.samples = samples;
    return group_form_factor(m, from, from_side, to, to_side,
                             [&](std::uint32_t i, std::uint32_t j) {
                                 o.seed = hash_key(i, j);
                                 return estimate(i, j, o);
                             });
}

FormFactorOptions many_rays(int rays) {
    FormFactorOptions o;
    o.rays_per_patch = rays;
    return o;
}

double disc_form_factor(double r1, double r2, double h) {
    const double a = r1 / h, b = r2 / h;
    const double s = 1.0 + (1.0 + b * b) / (a * a);
    return 0.5 * (s - std::sqrt(s * s - 4.0 * (r2 / r1) * (r2 / r1)));
}

// DESIGN.md: two coaxial parallel unit squares one apart, 0.1998 (0.19982 to five places).
TEST(FormFactors, ParallelUnitSquaresByRaysAndByAreaSampling) {
    PatchBuilder b;
    b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 4, k_grey);  // front +z
    const std::pair<std::size_t, std::size_t> lower{0, b.next()};
    b.quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, 4, k_grey);  // front -z
    const std::pair<std::size_t, std::size_t> upper{lower.second, b.next()};
    const mesh::Scene scene;
    const FormFactors ff = compute_form_factors(scene, b.mesh, many_rays(16384));
    const double exact = 0.19982;
    EXPECT_NEAR(ray_group(ff, b.mesh, lower, 0, upper, 0), exact, 0.01 * exact);
    EXPECT_NEAR(ray_group(ff, b.mesh, upper, 0, lower, 0), exact, 0.01 * exact);
    // Back sides see nothing of each other.
    EXPECT_EQ(ray_group(ff, b.mesh, lower, 1, upper, 1), 0.0);
    EXPECT_NEAR(area_group(b.mesh, lower, 0, upper, 0, 2048), exact, 0.01 * exact);
}

// DESIGN.md: two unit squares sharing an edge at 90 degrees, 0.2000 (0.20004).
TEST(FormFactors, PerpendicularSquaresSharingAnEdgeByRaysAndByAreaSampling) {
    PatchBuilder b;
    b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 4, k_grey);  // z = 0, front +z
    const std::pair<std::size_t, std::size_t> floor{0, b.next()};
    b.quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, 4, k_grey);  // x = 0, front +x
    const std::pair<std::size_t, std::size_t> wall{floor.second, b.next()};
    const mesh::Scene scene;
    const FormFactors ff = compute_form_factors(scene, b.mesh, many_rays(16384));
    const double exact = 0.20004;
    EXPECT_NEAR(ray_group(ff, b.mesh, floor, 0, wall, 0), exact, 0.01 * exact);
    EXPECT_NEAR(ray_group(ff, b.mesh, wall, 0, floor, 0), exact, 0.01 * exact);
    EXPECT_NEAR(area_group(b.mesh, floor, 0, wall, 0, 4096), exact, 0.01 * exact);
}

TEST(FormFactors, CoaxialDiscsMatchTheClosedFormByRaysAndByAreaSampling) {
    const double r1 = 0.5, r2 = 1.0, h = 1.0;
    // A 96-gon has 0.07% less area than its circle; the closed form is taken for the discs of
    // equal area, whose radii are sqrt(polygon area / pi).
    const int segments = 96;
    const double shrink = std::sqrt(std::sin(2.0 * M_PI / segments) / (2.0 * M_PI / segments));
    PatchBuilder b;
    b.disc({0, 0, 0}, {0, 0, 1}, float(r1), segments, k_grey);
    const std::pair<std::size_t, std::size_t> small{0, b.next()};
    b.disc({0, 0, float(h)}, {0, 0, -1}, float(r2), segments, k_grey);
    const std::pair<std::size_t, std::size_t> large{small.second, b.next()};
    const double exact = disc_form_factor(r1 * shrink, r2 * shrink, h);
    const mesh::Scene scene;
    const FormFactors ff = compute_form_factors(scene, b.mesh, many_rays(8192));
    EXPECT_NEAR(ray_group(ff, b.mesh, small, 0, large, 0), exact, 0.01 * exact);
    // Reciprocity turns it into F_21 = (A_1 / A_2) F_12.
    const double a1 = b.area_of(small.first, small.second);
    const double a2 = b.area_of(large.first, large.second);
    EXPECT_NEAR(ray_group(ff, b.mesh, large, 0, small, 0), exact * a1 / a2, 0.01 * exact * a1 / a2);
    EXPECT_NEAR(area_group(b.mesh, small, 0, large, 0, 64), exact, 0.01 * exact);
}

// The analytic emitter estimator replaces rays for the exchange with emitters: the parallel
// squares again, with the upper square emitting towards the lower one.
TEST(FormFactors, AnalyticEmitterExchangeMatchesTheClosedForm) {
    PatchBuilder b;
    b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 4, k_grey);
    const std::pair<std::size_t, std::size_t> lower{0, b.next()};
    b.quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, 4, k_grey, Rgb::Ones());
    const std::pair<std::size_t, std::size_t> upper{lower.second, b.next()};
    const mesh::Scene scene;
    FormFactorOptions o;
    o.rays_per_patch = 16;  // few rays: the exchange with the emitter must not depend on them
    const FormFactors ff = compute_form_factors(scene, b.mesh, o);
    EXPECT_EQ(ff.stats().emitters, 32u);
    EXPECT_NEAR(ray_group(ff, b.mesh, lower, 0, upper, 0), 0.19982, 0.002);
    // The emitters' back sides do not emit: the exchange with them is by rays (none here).
    EXPECT_EQ(ray_group(ff, b.mesh, lower, 0, upper, 1), 0.0);
}

TEST(FormFactors, PointToPolygonFactorOfADiscAndOfAPolygonCrossingTheHorizon) {
    // Point on the axis of a disc of radius r at height h: F = r^2 / (r^2 + h^2).
    const int segments = 720;
    double f = 0.0;
    const double r = 0.7, h = 0.4;
    for (int k = 0; k < segments; ++k) {
        const double t0 = 2 * M_PI * k / segments, t1 = 2 * M_PI * (k + 1) / segments;
        f += point_triangle_form_factor(
            Point3(0, 0, 0), Vec3(0, 0, 1), Point3(0, 0, float(h)),
            Point3(float(r * std::cos(t0)), float(r * std::sin(t0)), float(h)),
            Point3(float(r * std::cos(t1)), float(r * std::sin(t1)), float(h)));
    }
    const double polygon_area_ratio = std::sin(2 * M_PI / segments) / (2 * M_PI / segments);
    const double r2 = r * r * polygon_area_ratio;
    EXPECT_NEAR(f, r2 / (r2 + h * h), 1e-4);

    // A vertical triangle half below the receiver's horizon counts only its upper part.
    const Point3 x(0, 0, 0);
    const Vec3 n(0, 0, 1);
    const double whole = point_triangle_form_factor(x, n, {1, -1, -1}, {1, 1, -1}, {1, 0, 1});
    const double upper = point_triangle_form_factor(x, n, {1, -0.5f, 0}, {1, 0.5f, 0}, {1, 0, 1});
    EXPECT_GT(upper, 0.0);
    EXPECT_NEAR(whole, upper, 1e-7);
    EXPECT_EQ(point_triangle_form_factor(x, n, {1, -1, -1}, {1, 1, -1}, {1, 0, -0.1f}), 0.0);
}

// An emitter tilted so that part of the receiver lies behind its emitting side: the analytic
// estimator (front side only) must agree with plain gathering rays.
TEST(FormFactors, EmitterThatPartlyFacesAwayAgreesWithRays) {
    PatchBuilder b;
    b.quad({0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}, 6, k_grey);  // receiver, front +z
    const std::pair<std::size_t, std::size_t> floor{0, b.next()};
    // Emitter in the plane x - z = 0.5 (x from 1 to 1.8), facing (1, 0, -1) / sqrt 2: receiver
    // points with x < 0.5 are behind its emitting side.
    b.quad({1.0f, 0, 0.5f}, {1.0f, 1, 0.5f}, {1.8f, 1, 1.3f}, {1.8f, 0, 1.3f}, 3, k_grey,
           Rgb::Ones());
    const std::pair<std::size_t, std::size_t> lamp{floor.second, b.next()};
    ASSERT_GT(b.mesh.patches[lamp.first].normal.x(), 0.0f);
    ASSERT_LT(b.mesh.patches[lamp.first].normal.z(), 0.0f);
    const mesh::Scene scene;
    FormFactorOptions analytic;
    analytic.rays_per_patch = 64;
    analytic.emitter_receiver_samples = 64;
    FormFactorOptions rays = many_rays(16384);
    rays.analytic_emitters = false;
    const FormFactors fa = compute_form_factors(scene, b.mesh, analytic);
    const FormFactors fr = compute_form_factors(scene, b.mesh, rays);
    const double by_rays = ray_group(fr, b.mesh, floor, 0, lamp, 0);
    EXPECT_GT(by_rays, 0.02);
    EXPECT_NEAR(ray_group(fa, b.mesh, floor, 0, lamp, 0), by_rays, 0.02 * by_rays);
    // Patch by patch: receivers wholly behind the emitting side get nothing from it.
    for (std::size_t i = floor.first; i < floor.second; ++i) {
        const mesh::Patch& p = b.mesh.patches[i];
        bool behind = true;
        for (const auto v : p.vertices) {
            behind = behind && (b.mesh.positions[v] -
                                b.mesh.positions[b.mesh.patches[lamp.first].vertices[0]])
                                       .dot(b.mesh.patches[lamp.first].normal) <= 0.0f;
        }
        if (!behind) continue;
        for (std::size_t j = lamp.first; j < lamp.second; ++j) {
            EXPECT_EQ(fa.at(2 * i, 2 * j)[0], 0.0f);
        }
    }
}

TEST(FormFactors, ClosedCubeRowsSumToOneAndOutsideRaysAreLost) {
    PatchBuilder b;
    b.box_inward({0, 0, 0}, {1, 1, 1}, 4, k_grey);
    const mesh::Scene scene;
    const FormFactors ff = compute_form_factors(scene, b.mesh, many_rays(256));
    for (std::size_t i = 0; i < b.mesh.patches.size(); ++i) {
        EXPECT_NEAR(ff.row_sum(2 * i)[0], 1.0, 0.005) << "inside of patch " << i;
        EXPECT_EQ(ff.lost_fraction(2 * i), 0.0f);
        EXPECT_EQ(ff.row_sum(2 * i + 1)[0], 0.0f) << "outside of patch " << i;
        EXPECT_EQ(ff.lost_fraction(2 * i + 1), 1.0f);
    }
    EXPECT_EQ(ff.stats().rays_lost, b.mesh.patches.size() * 256u);
}

TEST(FormFactors, ClosedGeodesicSphereRowsSumToOne) {
    PatchBuilder b;
    b.sphere_inward({0.5f, -1, 2}, 3.0f, 6, k_grey);
    for (const mesh::Patch& p : b.mesh.patches) {
        ASSERT_LT(p.normal.dot(p.centroid - Point3(0.5f, -1, 2)), 0.0f);  // inward
    }
    const mesh::Scene scene;
    const FormFactors ff = compute_form_factors(scene, b.mesh, many_rays(256));
    double worst = 0.0;
    for (std::size_t i = 0; i < b.mesh.patches.size(); ++i) {
        worst = std::max(worst, std::fabs(double(ff.row_sum(2 * i)[0]) - 1.0));
    }
    EXPECT_LE(worst, 0.005);
}

// Reciprocity A_I F_IJ = A_J F_JI between the faces of a box (with a block inside, so there is
// occlusion), within four standard deviations of the two binomial estimates.
TEST(FormFactors, ReciprocityBetweenFacesWithinMonteCarloError) {
    PatchBuilder b;
    std::vector<std::pair<std::size_t, std::size_t>> faces;
    const float x1 = 2, y1 = 1, z1 = 1.5f;
    const int n = 3;
    std::size_t s = b.next();
    b.box_inward({0, 0, 0}, {x1, y1, z1}, n, k_grey);
    for (int f = 0; f < 6; ++f) faces.emplace_back(s + f * 2 * n * n, s + (f + 1) * 2 * n * n);
    b.quad({0.8f, 0.3f, 0.2f}, {0.8f, 0.3f, 1.3f}, {0.8f, 0.9f, 1.3f}, {0.8f, 0.9f, 0.2f}, 2,
           k_grey);
    faces.emplace_back(faces.back().second, b.next());
    const int rays = 1024;
    const mesh::Scene scene;
    const FormFactors ff = compute_form_factors(scene, b.mesh, many_rays(rays));
    int compared = 0;
    for (std::size_t i = 0; i < faces.size(); ++i) {
        for (std::size_t j = i + 1; j < faces.size(); ++j) {
            for (int si = 0; si < 2; ++si) {
                for (int sj = 0; sj < 2; ++sj) {
                    const double fij = ray_group(ff, b.mesh, faces[i], si, faces[j], sj);
                    const double fji = ray_group(ff, b.mesh, faces[j], sj, faces[i], si);
                    const double ai = b.area_of(faces[i].first, faces[i].second);
                    const double aj = b.area_of(faces[j].first, faces[j].second);
                    const double ki = double(rays) * (faces[i].second - faces[i].first);
                    const double kj = double(rays) * (faces[j].second - faces[j].first);
                    const double sigma =
                        std::sqrt(ai * ai * fij * (1 - fij) / ki + aj * aj * fji * (1 - fji) / kj);
                    EXPECT_NEAR(ai * fij, aj * fji, 4.0 * sigma + 1e-9)
                        << "groups " << i << ":" << si << " and " << j << ":" << sj;
                    if (fij > 0.0) ++compared;
                }
            }
        }
    }
    EXPECT_GT(compared, 20);
}

// Method of images: a mirror half a unit above a unit square makes the square see its own image
// one unit away, F = 0.1998 times the mirror's reflectance per channel.
TEST(FormFactors, MirrorPathsCarryTheMirrorReflectance) {
    PatchBuilder b;
    b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 4, k_grey);
    const std::pair<std::size_t, std::size_t> square{0, b.next()};
    SpecularScene s;
    const Rgb mirror(0.9f, 0.5f, 0.2f);
    const auto m = s.material(mesh::MaterialType::mirror, mirror);
    s.quad({-50, -50, 0.5f}, {-50, 50, 0.5f}, {50, 50, 0.5f}, {50, -50, 0.5f}, m);
    const FormFactors ff = compute_form_factors(s.scene, b.mesh, many_rays(16384));
    for (int c = 0; c < 3; ++c) {
        const double f = group_form_factor(b.mesh, square, 0, square, 0,
                                           [&](auto i, auto j) { return double(ff.at(i, j)[c]); });
        EXPECT_NEAR(f, 0.19982 * mirror[c], 0.01 * 0.19982 * mirror[c]) << "channel " << c;
    }
    EXPECT_EQ(ff.stats().rgb_nonzeros, ff.stats().nonzeros);  // every entry went via the mirror
    EXPECT_GT(ff.stats().specular_energy_fraction, 0.99);

    FormFactorOptions off = many_rays(256);
    off.specular_paths = false;
    const FormFactors none = compute_form_factors(s.scene, b.mesh, off);
    EXPECT_EQ(none.stats().nonzeros, 0u);
}

// Glass absorbs nothing: in a closed box with a glass sphere inside every ray still ends on a
// wall, whether it is reflected or refracted (chosen by Fresnel with weight 1).
TEST(FormFactors, GlassSphereInAClosedBoxKeepsRowSumsAtOne) {
    PatchBuilder b;
    b.box_inward({0, 0, 0}, {2, 2, 2}, 3, k_grey);
    SpecularScene s;
    s.sphere({1, 1, 1}, 0.6f, s.material(mesh::MaterialType::dielectric, Rgb::Ones(), 1.5f));
    const FormFactors ff = compute_form_factors(s.scene, b.mesh, many_rays(1024));
    for (std::size_t i = 0; i < b.mesh.patches.size(); ++i) {
        EXPECT_NEAR(ff.row_sum(2 * i)[0], 1.0, 0.005) << "patch " << i;
    }
    EXPECT_GT(ff.stats().specular_rays, 0u);
    EXPECT_GT(ff.stats().rgb_nonzeros, 0u);
}

// The caustic under a glass sphere: light from the emitter through the glass, shot from the
// emitter, must match what gathering rays from the floor find (in total over the floor).
TEST(FormFactors, CausticShotFromTheEmitterMatchesGatheringRays) {
    PatchBuilder b;
    b.quad({-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, 8, k_grey);  // floor, front +z
    const std::pair<std::size_t, std::size_t> floor{0, b.next()};
    b.quad({-0.6f, -0.6f, 3}, {-0.6f, 0.6f, 3}, {0.6f, 0.6f, 3}, {0.6f, -0.6f, 3}, 2, k_grey,
           Rgb::Ones());
    const std::pair<std::size_t, std::size_t> lamp{floor.second, b.next()};
    SpecularScene s;
    s.sphere({0, 0, 1.2f}, 0.7f, s.material(mesh::MaterialType::dielectric, Rgb::Ones(), 1.5f));

    // Power per unit emittance reaching the floor through the glass: sum_floor A_u F_ue(RGB part).
    auto specular_power = [&](const FormFactors& ff) {
        double p = 0.0;
        for (std::size_t i = floor.first; i < floor.second; ++i) {
            const auto cols = ff.rgb_columns(2 * i);
            const auto vals = ff.rgb_values(2 * i);
            for (std::size_t k = 0; k < cols.size(); ++k) {
                if (cols[k] / 2 >= lamp.first && cols[k] / 2 < lamp.second && cols[k] % 2 == 0) {
                    p += b.mesh.patches[i].area * double(vals[k][0]);
                }
            }
        }
        return p;
    };
    FormFactorOptions shot;
    shot.rays_per_patch = 64;
    shot.emitter_rays_per_patch = 32768;
    FormFactorOptions gathered = many_rays(16384);
    gathered.analytic_emitters = false;
    const double by_shooting = specular_power(compute_form_factors(s.scene, b.mesh, shot));
    const double by_gathering = specular_power(compute_form_factors(s.scene, b.mesh, gathered));
    EXPECT_GT(by_gathering, 0.05);
    EXPECT_NEAR(by_shooting, by_gathering, 0.03 * by_gathering);
}

TEST(FormFactors, SameBytesForOneAndTwoThreads) {
    PatchBuilder b;
    b.box_inward({0, 0, 0}, {2, 1, 1}, 3, k_grey);
    b.quad({0.8f, 0.4f, 0.98f}, {1.2f, 0.4f, 0.98f}, {1.2f, 0.6f, 0.98f}, {0.8f, 0.6f, 0.98f}, 2,
           k_grey, Rgb(3, 2, 1));
    b.quad({0.8f, 0.4f, 0.98f}, {0.8f, 0.6f, 0.98f}, {1.2f, 0.6f, 0.98f}, {1.2f, 0.4f, 0.98f}, 2,
           k_grey, Rgb(3, 2, 1));
    SpecularScene s;
    s.sphere({1.4f, 0.5f, 0.3f}, 0.25f, s.material(mesh::MaterialType::dielectric, Rgb::Ones()));
    s.sphere({0.5f, 0.5f, 0.3f}, 0.2f,
             s.material(mesh::MaterialType::mirror, Rgb(0.9f, 0.8f, 0.7f)));
    FormFactorOptions o;
    o.rays_per_patch = 128;
    o.emitter_rays_per_patch = 2048;
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        return compute_form_factors(s.scene, b.mesh, o);
    };
    const FormFactors one = run(1);
    const FormFactors two = run(2);
    auto same = [](auto x, auto y) {
        return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size_bytes()) == 0;
    };
    EXPECT_GT(one.stats().rgb_nonzeros, 0u);
    EXPECT_GT(one.stats().shadow_rays, 0u);
    EXPECT_TRUE(same(one.row_starts(), two.row_starts()));
    EXPECT_TRUE(same(one.all_columns(), two.all_columns()));
    EXPECT_TRUE(same(one.all_values(), two.all_values()));
    EXPECT_TRUE(same(one.rgb_row_starts(), two.rgb_row_starts()));
    EXPECT_TRUE(same(one.all_rgb_columns(), two.all_rgb_columns()));
    EXPECT_TRUE(same(one.all_rgb_values(), two.all_rgb_values()));
    // Rows are sorted by column.
    for (std::size_t u = 0; u < one.unknowns(); ++u) {
        const auto c = one.columns(u);
        EXPECT_TRUE(std::is_sorted(c.begin(), c.end()) &&
                    std::adjacent_find(c.begin(), c.end()) == c.end());
    }
    // A different seed gives different rows.
    o.seed = 2;
    const FormFactors other = run(2);
    EXPECT_FALSE(same(one.all_values(), other.all_values()));
}

TEST(FormFactors, BadOptionsThrowInputError) {
    PatchBuilder b;
    b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 1, k_grey);
    const mesh::Scene scene;
    FormFactorOptions o;
    o.rays_per_patch = -1;
    EXPECT_THROW(compute_form_factors(scene, b.mesh, o), InputError);
    o = {};
    o.specular_depth = -2;
    EXPECT_THROW(compute_form_factors(scene, b.mesh, o), InputError);
    o = {};
    o.emitter_receiver_samples = -1;
    EXPECT_THROW(compute_form_factors(scene, b.mesh, o), InputError);
    o = {};
    o.emitter_rays_per_patch = -5;
    EXPECT_THROW(compute_form_factors(scene, b.mesh, o), InputError);
    const AreaFormFactor area(b.mesh);
    AreaFormFactorOptions ao;
    ao.samples = 0;
    EXPECT_THROW(area(0, 2, ao), InputError);
    EXPECT_THROW(area(0, 99), InputError);
}

}  // namespace
}  // namespace radbake::radiosity
