#include "whitted/sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <set>
#include <vector>

namespace radbake::whitted {
namespace {

// Every elementary interval of area 2^-k (2^a by 2^(k-a) cells, for every a) holds exactly one
// of 2^k points: the (0, k, 2)-net property of the Sobol' (0,2)-sequence, which Owen
// scrambling and index shuffling keep.
bool is_zero_net(const std::vector<Vec2>& points, int k) {
    for (int a = 0; a <= k; ++a) {
        const int nx = 1 << a, ny = 1 << (k - a);
        std::vector<int> count(static_cast<std::size_t>(nx * ny), 0);
        for (const Vec2& p : points) {
            const int x = static_cast<int>(p.x() * nx), y = static_cast<int>(p.y() * ny);
            if (++count[static_cast<std::size_t>(y * nx + x)] > 1) return false;
        }
    }
    return true;
}

/// 256 points in [0, 1)^4 put 16 in each cell of a 4 x 4 grid in every 2D projection.
void expect_every_projection_stratified(const std::vector<std::array<float, 4>>& points) {
    ASSERT_EQ(points.size(), 256u);
    for (std::size_t i = 0; i < 4; ++i) {
        for (std::size_t j = i + 1; j < 4; ++j) {
            std::array<int, 16> cells{};
            for (const auto& p : points) {
                const int a = static_cast<int>(p[i] * 4), b = static_cast<int>(p[j] * 4);
                ++cells[static_cast<std::size_t>(a + 4 * b)];
            }
            for (int c : cells) EXPECT_EQ(c, 16) << "dimensions " << i << " and " << j;
        }
    }
}

TEST(Sobol, FirstDimensionsAreKnownValues) {
    // Van der Corput and Sobol' dimension 2: 0, 1/2, 1/4, 3/4 and 0, 1/2, 3/4, 1/4.
    const double x[] = {0, 0.5, 0.25, 0.75}, y[] = {0, 0.5, 0.75, 0.25};
    for (std::uint32_t i = 0; i < 4; ++i) {
        EXPECT_EQ(sobol_dimension0(i) * 0x1p-32, x[i]);
        EXPECT_EQ(sobol_dimension1(i) * 0x1p-32, y[i]);
    }
}

TEST(Sobol, FastScrambledPointEqualsTheDefinition) {
    // scrambled_sobol_2d takes shortcuts (cancelled bit reversals, Sobol's second dimension by
    // shifts and XORs); it must equal the plain composition of Burley's steps, with its seeds
    // derived as it documents.
    for (std::uint64_t seed : {0ull, 99ull}) {
        const std::uint64_t a = mix64(seed), b = mix64(seed ^ 0x9e3779b97f4a7c15ull);
        for (std::uint32_t i : {0u, 1u, 2u, 77u, 1000u, 65535u, 4000000000u}) {
            const std::uint32_t shuffled = owen_scramble(i, static_cast<std::uint32_t>(a));
            const std::uint32_t x =
                owen_scramble(sobol_dimension0(shuffled), static_cast<std::uint32_t>(a >> 32));
            const std::uint32_t y =
                owen_scramble(sobol_dimension1(shuffled), static_cast<std::uint32_t>(b >> 32));
            const Vec2 p = scrambled_sobol_2d(i, seed);
            EXPECT_EQ(p.x(), static_cast<float>(x >> 8) * 0x1p-24f) << i;
            EXPECT_EQ(p.y(), static_cast<float>(y >> 8) * 0x1p-24f) << i;
        }
    }
}

TEST(Sobol, ReversedSecondDimensionByShiftsEqualsTheGeneratorMatrix) {
    // sobol_dimension1 multiplies by the generator matrix one index bit at a time.
    Rng rng(7, 0, 0);
    for (int k = 0; k < 4096; ++k) {
        const std::uint32_t i = k < 1024 ? static_cast<std::uint32_t>(k) : rng.next_u32();
        EXPECT_EQ(detail::reversed_sobol1(i), detail::reverse_bits(sobol_dimension1(i))) << i;
    }
}

TEST(Sobol, AGridOfPointsEqualsThePointsOneAtATime) {
    // The path tracer's batch draw must give the same bits as PixelSampler's, lane by lane, with
    // each pixel's own seeds; 250 pixels cover the vector loop and its remainder.
    constexpr std::size_t pixels = 250;
    const std::vector<std::uint32_t> reversed = {0u, detail::reverse_bits(1u),
                                                 detail::reverse_bits(77u), 0xdeadbeefu};
    SobolSeedArrays seeds;
    seeds.resize(pixels);
    std::vector<SobolSeeds> one(pixels);
    for (std::size_t p = 0; p < pixels; ++p) {
        one[p] = sobol_seeds(mix64(p));
        seeds.shuffle[p] = one[p].shuffle;
        seeds.x[p] = one[p].x;
        seeds.y[p] = one[p].y;
    }
    std::vector<float> x(pixels * reversed.size()), y(x.size());
    scrambled_sobol_2d_grid(seeds, reversed, x, y);
    for (std::size_t s = 0; s < reversed.size(); ++s) {
        for (std::size_t p = 0; p < pixels; ++p) {
            const std::size_t i = s * pixels + p;
            const Vec2 point = scrambled_sobol_2d_reversed(reversed[s], one[p]);
            EXPECT_EQ(x[i], point.x()) << i;
            EXPECT_EQ(y[i], point.y()) << i;
            EXPECT_EQ(x[i], scrambled_sobol_x_reversed(reversed[s], one[p])) << i;
        }
    }
}

TEST(Sobol, AGridOfJoinedPointsEqualsTheDefinition) {
    // The joined pairs' batch draw (byte tables of the bit-reversed maps) against the plain
    // composition: Sobol' dimensions 2 and 3 at the partner's shuffled index, Owen-scrambled by
    // the pair's own seeds. 250 pixels cover the vector loop and its remainder.
    constexpr std::size_t pixels = 250;
    const std::vector<std::uint32_t> reversed = {0u, detail::reverse_bits(1u),
                                                 detail::reverse_bits(77u), 0xdeadbeefu};
    SobolSeedArrays partner, seeds;
    partner.resize(pixels);
    seeds.resize(pixels);
    for (std::size_t p = 0; p < pixels; ++p) {
        const SobolSeeds a = sobol_seeds(mix64(p)), b = sobol_seeds(mix64(p + 1000));
        partner.shuffle[p] = a.shuffle;
        seeds.shuffle[p] = b.shuffle;
        seeds.x[p] = b.x;
        seeds.y[p] = b.y;
    }
    std::vector<float> x(pixels * reversed.size()), y(x.size());
    scrambled_sobol_upper_grid(partner, seeds, reversed, x, y);
    for (std::size_t s = 0; s < reversed.size(); ++s) {
        for (std::size_t p = 0; p < pixels; ++p) {
            const std::size_t i = s * pixels + p;
            const std::uint32_t shuffled = detail::shuffled_index(reversed[s], partner.shuffle[p]);
            const float z =
                detail::to_unit_float(owen_scramble(sobol_dimension2(shuffled), seeds.x[p]));
            const float w =
                detail::to_unit_float(owen_scramble(sobol_dimension3(shuffled), seeds.y[p]));
            EXPECT_EQ(x[i], z) << i;
            EXPECT_EQ(y[i], w) << i;
            const Vec2 one = scrambled_sobol_upper_reversed(
                reversed[s], partner.shuffle[p], {seeds.shuffle[p], seeds.x[p], seeds.y[p]});
            EXPECT_EQ(one.x(), z) << i;
            EXPECT_EQ(one.y(), w) << i;
        }
    }
}

TEST(Sobol, ScrambledPrefixesAreZeroNets) {
    for (std::uint64_t seed : {0ull, 1ull, 12345ull}) {
        for (int k : {2, 5, 8, 10}) {
            std::vector<Vec2> points;
            for (std::uint32_t i = 0; i < (1u << k); ++i)
                points.push_back(scrambled_sobol_2d(i, seed));
            EXPECT_TRUE(is_zero_net(points, k)) << "seed " << seed << " k " << k;
        }
    }
}

TEST(Sobol, OwenScrambleIsABijectionThatKeepsPrefixes) {
    // Values that share their top b bits still share them after scrambling (nested permutation).
    std::set<std::uint32_t> seen;
    for (std::uint32_t i = 0; i < 4096; ++i) {
        const std::uint32_t x = i << 20;
        seen.insert(owen_scramble(x, 77u) >> 20);
        EXPECT_EQ(owen_scramble(x, 77u) >> 20, owen_scramble(x | 0xfffffu, 77u) >> 20);
    }
    EXPECT_EQ(seen.size(), 4096u);
}

TEST(PixelSampler, SameKeySameNumbersAndPairsAreDecorrelated) {
    for (SamplerKind kind : {SamplerKind::sobol, SamplerKind::independent}) {
        PixelStream pixel(kind, 9, 1234), same(kind, 9, 1234), next(kind, 9, 1235);
        PixelSampler a(pixel, 17), b(same, 17), c(next, 17);
        for (int d = 0; d < 40; ++d) {  // past k_sobol_pairs: the Rng fallback too
            const Vec2 va = a.next_2d(), vb = b.next_2d(), vc = c.next_2d();
            EXPECT_EQ(va, vb);
            EXPECT_NE(va, vc);
            EXPECT_GE(va.minCoeff(), 0.0f);
            EXPECT_LT(va.maxCoeff(), 1.0f);
        }
    }
    // Two dimension pairs of one pixel: their correlation over 4096 samples is small.
    double sum_xy = 0, sum_x = 0, sum_y = 0;
    constexpr int n = 4096;
    PixelStream stream(SamplerKind::sobol, 3, 99);
    for (int s = 0; s < n; ++s) {
        PixelSampler p(stream, static_cast<std::uint32_t>(s));
        const float x = p.next_2d().x();
        const float y = p.next_2d().x();
        sum_x += x;
        sum_y += y;
        sum_xy += x * y;
    }
    const double cov = sum_xy / n - (sum_x / n) * (sum_y / n);
    EXPECT_NEAR(cov / (1.0 / 12.0), 0.0, 0.08);
}

TEST(PixelSampler, OneValueIsTheFirstOfItsPairAndUsesThePairUp) {
    // next_1d skips the y it drops; it must still return next_2d's x and move past the pair.
    for (SamplerKind kind : {SamplerKind::sobol, SamplerKind::independent}) {
        PixelStream one(kind, 5, 321), two(kind, 5, 321);
        for (std::uint32_t s = 0; s < 64; ++s) {
            PixelSampler a(one, s), b(two, s);
            for (int d = 0; d < 40; ++d) {  // past k_sobol_pairs: the Rng fallback too
                if (d % 3 == 0) {
                    EXPECT_EQ(a.next_1d(), b.next_2d().x()) << "sample " << s << " pair " << d;
                } else {
                    EXPECT_EQ(a.next_2d(), b.next_2d()) << "sample " << s << " pair " << d;
                }
            }
        }
    }
}

TEST(PixelSampler, EachPairOfAPixelIsStratified) {
    // The 256 samples of one pixel form a (0, 8, 2)-net in every Sobol' dimension pair.
    PixelStream stream(SamplerKind::sobol, 5, 4321);
    for (int pair = 0; pair < 6; ++pair) {
        std::vector<Vec2> points;
        for (std::uint32_t s = 0; s < 256; ++s) {
            PixelSampler p(stream, s);
            Vec2 v;
            for (int d = 0; d <= pair; ++d) v = p.next_2d();
            points.push_back(v);
        }
        EXPECT_TRUE(is_zero_net(points, 8)) << "pair " << pair;
    }
}

TEST(Sobol, DimensionsTwoAndThreeAreJoeAndKuos) {
    // The third and fourth dimensions of the Sobol' sequence (Joe and Kuo's 3 and 4), first
    // eight points in index order, in eighths.
    const int third[8] = {0, 4, 6, 2, 3, 7, 5, 1};
    const int fourth[8] = {0, 4, 6, 2, 1, 5, 7, 3};
    for (std::uint32_t i = 0; i < 8; ++i) {
        EXPECT_EQ(sobol_dimension2(i), static_cast<std::uint32_t>(third[i]) << 29) << i;
        EXPECT_EQ(sobol_dimension3(i), static_cast<std::uint32_t>(fourth[i]) << 29) << i;
    }
}

TEST(PixelSampler, CameraSamplesAreStratifiedAcrossFilmAndLens) {
    // A defocused pixel integrates over film and lens together, so every 2D projection of the
    // 4D camera samples, the film-lens ones too, puts its 256 points 16 to each cell of a 4 x 4
    // grid. Two independently scrambled pairs (the next_2d draws) do not.
    PixelStream stream(SamplerKind::sobol, 3, 777);
    std::vector<std::array<float, 4>> points;
    int unpaired_max = 0;
    std::array<int, 16> unpaired{};
    for (std::uint32_t s = 0; s < 256; ++s) {
        PixelSampler joint(stream, s);
        const CameraSample cs = camera_sample(joint, true);
        points.push_back({cs.film.x(), cs.film.y(), cs.lens.x(), cs.lens.y()});
        PixelSampler plain(stream, s);
        const Vec2 film = plain.next_2d(), lens = plain.next_2d();
        EXPECT_EQ(film, cs.film);  // the film offset is the same as without a lens
        ++unpaired[static_cast<std::size_t>(int(film.x() * 4) + 4 * int(lens.x() * 4))];
    }
    for (int c : unpaired) unpaired_max = std::max(unpaired_max, c);
    EXPECT_GT(unpaired_max, 16);  // the test can tell stratified from not
    expect_every_projection_stratified(points);
    // The next pair after a camera sample is the third of the pixel's pairs either way.
    PixelSampler after_joint(stream, 9), after_plain(stream, 9);
    camera_sample(after_joint, true);
    after_plain.next_2d();
    after_plain.next_2d();
    EXPECT_EQ(after_joint.next_2d(), after_plain.next_2d());
}

TEST(PixelSampler, AJoinedPairIsStratifiedWithItsPartner) {
    // The path tracer joins the second bounce's BSDF pair to the first's across the light pair
    // between them: the 256 4D points (partner, joined) put 16 in each cell of a 4 x 4 grid in
    // every 2D projection, as one Sobol' point's dimensions 0 to 3 do. A plain pair does not.
    PixelStream stream(SamplerKind::sobol, 5, 4242);
    std::vector<std::array<float, 4>> points;
    std::array<int, 16> plain_cells{};
    for (std::uint32_t s = 0; s < 256; ++s) {
        PixelSampler joined(stream, s);
        joined.next_2d();  // pair 0
        const std::uint32_t partner = joined.pair_index();
        const Vec2 a = joined.next_2d();  // pair 1
        joined.next_2d();                 // pair 2, between them
        const Vec2 b = joined.next_2d_joined(partner);
        points.push_back({a.x(), a.y(), b.x(), b.y()});
        EXPECT_EQ(joined.pair_index(), 4u);  // one pair used up
        PixelSampler plain(stream, s);
        plain.next_2d();
        EXPECT_EQ(plain.next_2d(), a);  // the partner is an ordinary pair
        plain.next_2d();
        const Vec2 c = plain.next_2d();
        ++plain_cells[static_cast<std::size_t>(int(a.x() * 4) + 4 * int(c.x() * 4))];
    }
    EXPECT_GT(*std::max_element(plain_cells.begin(), plain_cells.end()), 16);
    expect_every_projection_stratified(points);
    // With the independent sampler, or a partner that is not earlier, an ordinary pair.
    PixelStream independent(SamplerKind::independent, 5, 4242);
    PixelSampler i1(independent, 3), i2(independent, 3);
    EXPECT_EQ(i1.next_2d_joined(0), i2.next_2d());
    PixelSampler late(stream, 3), plain(stream, 3);
    EXPECT_EQ(late.next_2d_joined(0), plain.next_2d());
}

}  // namespace
}  // namespace radbake::whitted
