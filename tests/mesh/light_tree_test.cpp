#include "mesh/light_tree.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <optional>
#include <vector>

#include "mesh/emitters.h"
#include "mesh/random.h"
#include "tests/whitted/chi_square.h"

namespace radbake::mesh {
namespace {

Vec3 random_unit(Rng& rng) {
    const float z = 2.0f * rng.uniform() - 1.0f;
    const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    const float phi = 2.0f * k_pi * rng.uniform();
    return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}

Point3 random_point(Rng& rng, float extent) {
    return Point3(extent * (2.0f * rng.uniform() - 1.0f), extent * (2.0f * rng.uniform() - 1.0f),
                  extent * (2.0f * rng.uniform() - 1.0f));
}

/// A shading point in the cube [-extent, extent]^3 with a random unit normal.
struct Receiver {
    Point3 p;
    Vec3 n;
};
Receiver random_receiver(Rng& rng, float extent) {
    const Point3 p = random_point(rng, extent);
    return {p, random_unit(rng)};
}

Emitter triangle(const Point3& a, const Point3& b, const Point3& c) {
    Emitter e;
    e.p0 = a;
    e.p1 = b;
    e.p2 = c;
    const Vec3 cross = (b - a).cross(c - a);
    e.area = 0.5f * cross.norm();
    e.normal = cross.normalized();
    e.radiance = Rgb::Ones();
    return e;
}

/// Random small triangles scattered in a box, facing anywhere, with powers from 0.1 to 10.
struct Scattered {
    std::vector<Emitter> emitters;
    std::vector<double> power;
};
Scattered scattered(int count, std::uint64_t seed) {
    Rng rng(seed);
    Scattered s;
    for (int i = 0; i < count; ++i) {
        const Point3 c = random_point(rng, 5.0f);
        const Point3 a = c + 0.3f * random_unit(rng), b = c + 0.3f * random_unit(rng);
        s.emitters.push_back(triangle(c, a, b));
        s.power.push_back(0.1 + 9.9 * rng.uniform_double());
    }
    return s;
}

TEST(LightTree, ProbabilitiesAddUpToTheChoicesThatSucceed) {
    // A subtree whose bounds may light p but none of whose children can loses its share: a
    // choice that falls there is empty. So the emitters' probabilities add up to the share of
    // u in [0, 1) for which choose() returns an emitter, at most 1, and that emitter's
    // probability is the one choose() reports, to the last bit, as MIS needs.
    constexpr int k_grid = 1 << 14;
    for (const int count : {1, 2, 3, 7, 64, 301}) {
        const Scattered s = scattered(count, 100 + static_cast<std::uint64_t>(count));
        const LightTree tree(s.emitters, s.power);
        Rng rng(7);
        int full = 0;
        for (int trial = 0; trial < 25; ++trial) {
            const auto [p, n] = random_receiver(rng, 7.0f);
            double sum = 0.0;
            for (std::size_t e = 0; e < s.emitters.size(); ++e) {
                sum += tree.probability(p, n, static_cast<std::uint32_t>(e));
            }
            int chosen = 0;
            for (int k = 0; k < k_grid; ++k) {
                const auto c = tree.choose(p, n, (static_cast<float>(k) + 0.5f) / k_grid);
                if (!c) continue;
                ++chosen;
                ASSERT_EQ(c->probability, tree.probability(p, n, c->emitter));
                ASSERT_GE(c->u, 0.0f);
                ASSERT_LT(c->u, 1.0f);
            }
            EXPECT_LE(sum, 1.0 + 1e-5);
            // Each of the at most 2 count - 1 nodes' shares ends within one grid step.
            EXPECT_NEAR(static_cast<double>(chosen) / k_grid, sum, 2.0 * count / k_grid + 1e-5)
                << count << " emitters";
            if (sum > 1.0 - 1e-5) ++full;
        }
        if (count <= 2) {
            EXPECT_GT(full, 0);
        }
    }
}

TEST(LightTree, ChoicesFollowTheirProbabilities) {
    const Scattered s = scattered(40, 5);
    const LightTree tree(s.emitters, s.power);
    const Point3 p(0.5f, -1.0f, 2.0f);
    const Vec3 n = Vec3(0.2f, 1.0f, -0.3f).normalized();
    constexpr int k_draws = 200000;
    // One bin per emitter and a last one for the choices that come back empty.
    const std::size_t none = s.emitters.size();
    std::vector<double> observed(none + 1, 0.0), expected(none + 1, 0.0);
    // Within each emitter's share the stretched value must be uniform again: its mean is 1/2.
    std::vector<double> u_sum(none, 0.0);
    for (int k = 0; k < k_draws; ++k) {
        const std::optional<LightChoice> c =
            tree.choose(p, n, (static_cast<float>(k) + 0.5f) / k_draws);
        if (!c) {
            observed[none] += 1.0;
            continue;
        }
        observed[c->emitter] += 1.0;
        u_sum[c->emitter] += c->u;
    }
    double sum = 0.0;
    for (std::size_t e = 0; e < none; ++e) {
        const double probability = tree.probability(p, n, std::uint32_t(e));
        sum += probability;
        expected[e] = k_draws * probability;
        if (observed[e] > 1000.0) {
            EXPECT_NEAR(u_sum[e] / observed[e], 0.5, 0.01);
        }
    }
    expected[none] = k_draws * std::max(0.0, 1.0 - sum);
    EXPECT_GT(sum, 0.5);  // most choices find an emitter here
    const test::ChiSquareResult r = test::chi_square(observed, expected);
    EXPECT_GT(r.p_value, 0.01) << "chi2 " << r.statistic << " dof " << r.degrees_of_freedom;
    EXPECT_EQ(r.impossible, 0.0);
}

TEST(LightTree, NeverRulesOutAnEmitterThatCanLightThePoint) {
    // Wherever some point of a triangle is above the receiver's horizon and faces the receiver
    // with its front, that triangle must keep a nonzero probability.
    const Scattered s = scattered(120, 9);
    const LightTree tree(s.emitters, s.power);
    Rng rng(11);
    int checked = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const auto [p, n] = random_receiver(rng, 6.0f);
        for (std::size_t i = 0; i < s.emitters.size(); ++i) {
            const Emitter& e = s.emitters[i];
            bool can_light = false;
            for (int k = 0; k < 16 && !can_light; ++k) {
                const auto b = sample_triangle(Vec2(rng.uniform(), rng.uniform()));
                const Point3 y = b[0] * e.p0 + b[1] * e.p1 + b[2] * e.p2;
                can_light = (y - p).dot(n) > 0.0f && (p - y).dot(e.normal) > 0.0f;
            }
            if (!can_light) continue;
            ++checked;
            EXPECT_GT(tree.probability(p, n, static_cast<std::uint32_t>(i)), 0.0f);
        }
    }
    EXPECT_GT(checked, 1000);
}

TEST(LightTree, RulesOutLightsBehindTheReceiverOrFacingAway) {
    // One lamp high above facing down, one far below facing down.
    std::vector<Emitter> emitters = {
        triangle(Point3(0, 10, 0), Point3(1, 10, 0), Point3(0, 10, 1)),
        triangle(Point3(0, -10, 0), Point3(1, -10, 0), Point3(0, -10, 1))};
    ASSERT_LT(emitters[0].normal.y(), 0.0f);
    ASSERT_LT(emitters[1].normal.y(), 0.0f);
    const std::vector<double> power = {1.0, 1.0};
    const LightTree tree(emitters, power);
    // A floor point facing up sees only the upper lamp; the lower one faces away from it too.
    EXPECT_EQ(tree.probability(Point3::Zero(), Vec3::UnitY(), 0), 1.0f);
    EXPECT_EQ(tree.probability(Point3::Zero(), Vec3::UnitY(), 1), 0.0f);
    // Facing down, its horizon hides the upper lamp and the lower lamp shows it its back.
    EXPECT_FALSE(tree.choose(Point3::Zero(), -Vec3::UnitY(), 0.5f).has_value());
    // Zero-power emitters are never chosen.
    const LightTree dark(emitters, std::vector<double>{0.0, 1.0});
    EXPECT_EQ(dark.probability(Point3(0, -20, 0), Vec3::UnitY(), 0), 0.0f);
    EXPECT_EQ(dark.probability(Point3(0, -20, 0), Vec3::UnitY(), 1), 1.0f);
}

TEST(LightTree, PrefersTheNearLampOfEqualPower) {
    // Two equal lamps 1 m and 10 m away: the near one gets most samples (power / d^2).
    std::vector<Emitter> emitters = {
        triangle(Point3(0, 1, 0), Point3(0.1f, 1, 0), Point3(0, 1, 0.1f)),
        triangle(Point3(10, 1, 0), Point3(10.1f, 1, 0), Point3(10, 1, 0.1f))};
    const LightTree tree(emitters, std::vector<double>{1.0, 1.0});
    EXPECT_GT(tree.probability(Point3(0.03f, 0, 0.03f), Vec3::UnitY(), 0), 0.95f);
}

TEST(LightTree, TrianglesThatShareCornersAreOneLampChosenByPower) {
    // Two quads of two triangles each (the second quad's triangles of areas 1 and 3): two
    // lamps. Within a lamp the triangles go by power wherever the lamp is chosen.
    const Point3 a(0, 2, 0), b(1, 2, 0), c(1, 2, 1), d(0, 2, 1);
    const Point3 e(5, 2, 0), f(7, 2, 0), g(7, 2, 1), h(5, 2, 1);
    std::vector<Emitter> emitters = {triangle(a, b, c), triangle(e, f, g), triangle(a, c, d),
                                     triangle(e, g, h)};
    const std::vector<double> power = {1.0, 1.0, 1.0, 3.0};
    const LightTree tree(emitters, power);
    EXPECT_EQ(tree.lamp_count(), 2u);
    Rng rng(4);
    for (int trial = 0; trial < 20; ++trial) {
        const Point3 p(8.0f * rng.uniform() - 1.0f, 0.0f, 2.0f * rng.uniform() - 0.5f);
        const float lamp0 =
            tree.probability(p, Vec3::UnitY(), 0) + tree.probability(p, Vec3::UnitY(), 2);
        EXPECT_NEAR(tree.probability(p, Vec3::UnitY(), 0), 0.5f * lamp0, 1e-6f);
        const float lamp1 = 1.0f - lamp0;
        EXPECT_NEAR(tree.probability(p, Vec3::UnitY(), 1), 0.25f * lamp1, 1e-6f);
        EXPECT_NEAR(tree.probability(p, Vec3::UnitY(), 3), 0.75f * lamp1, 1e-6f);
    }
    // A single lamp is chosen everywhere, by power alone: no bounds to evaluate.
    const LightTree one(std::span<const Emitter>(emitters).first(1),
                        std::span<const double>(power).first(1));
    EXPECT_EQ(one.lamp_count(), 1u);
    EXPECT_EQ(one.probability(Point3(0, 5, 0), Vec3::UnitY(), 0), 1.0f);
}

TEST(LightTree, ChoosesForManyValuesAsChooseDoesForEach) {
    // A fan of triangles around one corner is one lamp. For fans of 1 to 12 triangles of random
    // powers (more than 8 takes the bisection), the batch gives choose()'s emitter, probability
    // and stretched value bit for bit, at random values, at the CDF's own entries and at the
    // ends of [0, 1).
    Rng rng(21);
    for (const int count : {1, 2, 3, 5, 8, 9, 12}) {
        std::vector<Emitter> emitters;
        std::vector<double> power;
        const Point3 centre(0, 2, 0);
        for (int k = 0; k < count; ++k) {
            const float a0 = 2.0f * k_pi * static_cast<float>(k) / static_cast<float>(count + 1);
            const float a1 =
                2.0f * k_pi * static_cast<float>(k + 1) / static_cast<float>(count + 1);
            emitters.push_back(triangle(centre, centre + Vec3(std::cos(a1), 0, std::sin(a1)),
                                        centre + Vec3(std::cos(a0), 0, std::sin(a0))));
            power.push_back(0.1 + 9.9 * rng.uniform_double());
        }
        const LightTree tree(emitters, power);
        ASSERT_TRUE(tree.single_lamp()) << count;
        std::vector<float> u = {0.0f, 0x1.fffffep-1f, 0.5f};
        float c = 0.0f;  // near each entry of the CDF, and the floats on either side
        for (int k = 0; k + 1 < count; ++k) {
            c += tree.probability(Point3::Zero(), Vec3::UnitY(), static_cast<std::uint32_t>(k));
            for (const float x : {std::nextafter(c, 0.0f), c, std::nextafter(c, 1.0f)}) {
                u.push_back(x);
            }
        }
        for (int i = 0; i < 600; ++i) u.push_back(rng.uniform());
        std::vector<std::uint32_t> emitter(u.size());
        std::vector<float> probability(u.size()), stretched(u.size());
        tree.choose_in_single_lamp(u, emitter, probability, stretched);
        for (std::size_t i = 0; i < u.size(); ++i) {
            const std::optional<LightChoice> one =
                tree.choose(Point3(0, 0, 0), Vec3::UnitY(), u[i]);
            ASSERT_TRUE(one.has_value());
            EXPECT_EQ(emitter[i], one->emitter) << count << " " << u[i];
            EXPECT_EQ(std::bit_cast<std::uint32_t>(probability[i]),
                      std::bit_cast<std::uint32_t>(one->probability));
            EXPECT_EQ(std::bit_cast<std::uint32_t>(stretched[i]),
                      std::bit_cast<std::uint32_t>(one->u))
                << count << " " << u[i];
        }
    }
    // Two lamps: the choice depends on the point, and the batch is not offered.
    const std::vector<Emitter> two = {triangle(Point3(0, 2, 0), Point3(1, 2, 0), Point3(1, 2, 1)),
                                      triangle(Point3(5, 2, 0), Point3(6, 2, 0), Point3(6, 2, 1))};
    const std::vector<double> equal = {1.0, 1.0};
    EXPECT_FALSE(LightTree(two, equal).single_lamp());
}

// Irradiance at p (normal n) from a triangle of radiance 1 wholly above p's horizon and facing
// p: Lambert's formula, (1/2) sum over edges of the angle they subtend times their unit
// normal, dotted with n.
double lambert_irradiance(const Emitter& e, const Point3& p, const Vec3& n) {
    const Eigen::Vector3d v[3] = {(e.p0 - p).cast<double>(), (e.p1 - p).cast<double>(),
                                  (e.p2 - p).cast<double>()};
    Eigen::Vector3d phi = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d a = v[i].normalized(), b = v[(i + 1) % 3].normalized();
        const double theta = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
        phi += 0.5 * theta * a.cross(b).normalized();
    }
    return std::fabs(phi.dot(n.cast<double>()));
}

TEST(LightTree, LightSamplesGiveLambertsIrradiance) {
    // A ceiling of small lamps over a floor point: the estimator cos / pdf with the tree's
    // choice must average to the sum of the lamps' closed-form irradiances, as with the power
    // table; and pdf() must give each sample's density back.
    Scene scene;
    Material lamp;
    lamp.emission = Rgb::Ones();
    scene.materials = {lamp};
    TriangleMesh m;
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) {
            const float x = -3.0f + static_cast<float>(i), z = -3.0f + static_cast<float>(j);
            const auto base = static_cast<std::uint32_t>(m.positions.size());
            m.positions.push_back(Point3(x, 2.0f, z));
            m.positions.push_back(Point3(x + 0.4f, 2.0f, z));
            m.positions.push_back(Point3(x, 2.0f, z + 0.4f));
            m.triangles.push_back({base, base + 1, base + 2});  // faces down
            m.face_material.push_back(0);
        }
    }
    scene.meshes.push_back(m);
    const EmitterSet lights(scene);
    ASSERT_EQ(lights.emitters().size(), 36u);
    ASSERT_LT(lights.emitters()[0].normal.y(), 0.0f);
    const Point3 p(0.7f, 0.0f, -0.4f);
    const Vec3 n = Vec3(0.1f, 1.0f, 0.05f).normalized();
    double expected = 0.0;
    for (const Emitter& e : lights.emitters()) expected += lambert_irradiance(e, p, n);

    constexpr int k_samples = 400000;
    Rng rng(3);
    double tree_sum = 0.0, tree_sum2 = 0.0, power_sum = 0.0;
    for (int k = 0; k < k_samples; ++k) {
        const Vec2 u(rng.uniform(), rng.uniform());
        if (const auto ls = lights.sample(p, n, u)) {
            const double f = ls->direction.dot(n) / ls->pdf;
            tree_sum += f;
            tree_sum2 += f * f;
            const float back = lights.pdf(p, n, ls->emitter, ls->position);
            EXPECT_NEAR(back / ls->pdf, 1.0f, 1e-4f);
        }
        if (const auto ls = lights.sample(p, u)) power_sum += ls->direction.dot(n) / ls->pdf;
    }
    const double tree_mean = tree_sum / k_samples, power_mean = power_sum / k_samples;
    const double tree_error =
        std::sqrt((tree_sum2 / k_samples - tree_mean * tree_mean) / k_samples);
    EXPECT_NEAR(tree_mean, expected, 4.0 * tree_error) << "tree";
    EXPECT_NEAR(power_mean, expected, 0.01 * expected) << "power table";
    EXPECT_LT(tree_error, 0.01 * expected);
}

}  // namespace
}  // namespace radbake::mesh
