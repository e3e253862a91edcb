#include "whitted/sampler.h"

#include <array>

namespace radbake::whitted {

using detail::laine_karras_permutation;
using detail::reverse_bits;
using detail::to_unit_float;

std::uint32_t sobol_dimension0(std::uint32_t index) { return reverse_bits(index); }

std::uint32_t sobol_dimension1(std::uint32_t index) {
    std::uint32_t r = 0;
    for (std::uint32_t v = 1u << 31; index != 0; index >>= 1, v ^= v >> 1) {
        if (index & 1u) r ^= v;
    }
    return r;
}

namespace {

// Direction numbers V_1..V_32 (V_k in the top k bits) of a Sobol' dimension with Joe and Kuo's
// (s, a, m_1..m_s): V_k = m_k 2^(32-k) for k <= s, then their recurrence.
constexpr std::array<std::uint32_t, 32> sobol_directions(int s, std::uint32_t a,
                                                         std::array<std::uint32_t, 3> m) {
    std::array<std::uint32_t, 32> v{};
    for (int k = 1; k <= 32; ++k) {
        std::uint32_t x = 0;
        if (k <= s) {
            x = m[static_cast<std::size_t>(k - 1)] << (32 - k);
        } else {
            const std::uint32_t back = v[static_cast<std::size_t>(k - s - 1)];
            x = back ^ (back >> s);
            for (int i = 1; i <= s - 1; ++i) {
                if ((a >> (s - 1 - i)) & 1u) x ^= v[static_cast<std::size_t>(k - i - 1)];
            }
        }
        v[static_cast<std::size_t>(k - 1)] = x;
    }
    return v;
}

/// A linear map over GF(2)^32 as XOR tables over the four bytes of its input.
using ByteTables = std::array<std::array<std::uint32_t, 256>, 4>;
constexpr std::uint32_t apply(const ByteTables& t, std::uint32_t s) {
    return t[0][s & 0xffu] ^ t[1][(s >> 8) & 0xffu] ^ t[2][(s >> 16) & 0xffu] ^ t[3][s >> 24];
}

// The tables of a Sobol' dimension's generator matrix, from its direction numbers.
constexpr ByteTables make_sobol_tables(const std::array<std::uint32_t, 32>& v) {
    ByteTables tables{};
    for (int b = 0; b < 4; ++b) {
        for (std::uint32_t e = 0; e < 256; ++e) {
            std::uint32_t r = 0;
            for (int j = 0; j < 8; ++j) {
                if (e & (1u << j)) r ^= v[static_cast<std::size_t>(8 * b + j)];
            }
            tables[static_cast<std::size_t>(b)][e] = r;
        }
    }
    return tables;
}
constexpr ByteTables k_sobol2 = make_sobol_tables(sobol_directions(2, 1, {1, 3, 0}));
constexpr ByteTables k_sobol3 = make_sobol_tables(sobol_directions(3, 1, {1, 3, 1}));

// The same maps between bit-reversed index and bit-reversed value, for the joined pairs:
// x -> reverse_bits(sobol(reverse_bits(x))), also linear over GF(2). A pair's shuffle hash and
// Owen scramble both work on reversed values (scrambled_x), so with these tables the joined
// draw needs no bit reversal but the last.
constexpr ByteTables make_reversed_tables(const ByteTables& t) {
    ByteTables r{};
    for (std::uint32_t b = 0; b < 4; ++b) {
        for (std::uint32_t e = 0; e < 256; ++e) {
            r[b][e] = reverse_bits(apply(t, reverse_bits(e << (8 * b))));
        }
    }
    return r;
}
constexpr ByteTables k_reversed_sobol2 = make_reversed_tables(k_sobol2);
constexpr ByteTables k_reversed_sobol3 = make_reversed_tables(k_sobol3);

/// scrambled_sobol_upper_reversed's coordinate: owen_scramble(sobol(shuffled), seed), from the
/// pre-reversal shuffle hash z = reverse_bits(shuffled).
inline float upper_coordinate(const ByteTables& reversed, std::uint32_t z, std::uint32_t seed) {
    return to_unit_float(reverse_bits(laine_karras_permutation(apply(reversed, z), seed)));
}

}  // namespace

std::uint32_t sobol_dimension2(std::uint32_t index) { return apply(k_sobol2, index); }
std::uint32_t sobol_dimension3(std::uint32_t index) { return apply(k_sobol3, index); }

std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
    return reverse_bits(laine_karras_permutation(reverse_bits(x), seed));
}

SobolSeeds sobol_seeds(std::uint64_t seed) {
    const std::uint64_t a = mix64(seed);
    const std::uint64_t b = mix64(seed ^ 0x9e3779b97f4a7c15ull);
    return SobolSeeds{static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(a >> 32),
                      static_cast<std::uint32_t>(b >> 32)};
}

Vec2 scrambled_sobol_upper_reversed(std::uint32_t reversed_index, std::uint32_t partner_shuffle,
                                    const SobolSeeds& seeds) {
    const std::uint32_t z = laine_karras_permutation(reversed_index, partner_shuffle);
    return Vec2(upper_coordinate(k_reversed_sobol2, z, seeds.x),
                upper_coordinate(k_reversed_sobol3, z, seeds.y));
}

Vec2 scrambled_sobol_2d(std::uint32_t index, std::uint64_t seed) {
    return scrambled_sobol_2d_reversed(reverse_bits(index), sobol_seeds(seed));
}

namespace {

/// The loop of both grids: point(reversed_index[s], shuffle[p], seeds.x[p], seeds.y[p], x, y)
/// writes the point of sample s and pixel p into x[s * pixels + p] and y[s * pixels + p].
/// Inlined into each, so that it vectorises with the point's arithmetic.
template <class Point>
inline void fill_grid(const std::vector<std::uint32_t>& shuffle_seeds, const SobolSeedArrays& seeds,
                      std::span<const std::uint32_t> reversed_index, std::span<float> x,
                      std::span<float> y, const Point& point) {
    const std::size_t pixels = seeds.x.size();
    const std::uint32_t* __restrict shuffle = shuffle_seeds.data();
    const std::uint32_t* __restrict seed_x = seeds.x.data();
    const std::uint32_t* __restrict seed_y = seeds.y.data();
    for (std::size_t s = 0; s < reversed_index.size(); ++s) {
        const std::uint32_t reversed = reversed_index[s];
        float* __restrict out_x = x.data() + s * pixels;
        float* __restrict out_y = y.data() + s * pixels;
        for (std::size_t p = 0; p < pixels; ++p) {
            point(reversed, shuffle[p], seed_x[p], seed_y[p], out_x[p], out_y[p]);
        }
    }
}

}  // namespace

namespace {

/// scrambled_sobol_2d_grid's loop, inlined into each of its copies below.
inline void sobol_2d_grid_loop(const SobolSeedArrays& seeds,
                               std::span<const std::uint32_t> reversed_index, std::span<float> x,
                               std::span<float> y) {
    fill_grid(seeds.shuffle, seeds, reversed_index, x, y,
              [](std::uint32_t r, std::uint32_t shuffle, std::uint32_t sx, std::uint32_t sy,
                 float& out_x, float& out_y) {
                  const std::uint32_t shuffled = detail::shuffled_index(r, shuffle);
                  out_x = to_unit_float(detail::scrambled_x(shuffled, sx));
                  out_y = to_unit_float(detail::scrambled_y(shuffled, sy));
              });
}

// Both grids are compiled for three instruction sets and chosen when the program runs, as Embree
// chooses its kernels: x86-64's baseline (SSE2) has no 32-bit vector multiply, so only the AVX2
// and AVX-512 copies run as vector loops. Integer arithmetic, so every copy gives the same bits.
// GCC 12's AVX-512 clone keeps 256-bit vectors (its tuning prefers them); the plain grid's
// multiplies and byte shuffles take half the time with 512-bit ones (perf of a 128-spp Cornell
// render: 4.2% of the samples -> 2.1%), so with GCC its AVX-512 copy has a target of its own.
// The joined pairs' grid is gathers, and no faster so (1.4% either way).
#if defined(__x86_64__) && defined(__GNUC__)
#if defined(__clang__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#else
__attribute__((target_clones("avx2", "default")))
#endif
void sobol_2d_grid_cloned(const SobolSeedArrays& seeds,
                          std::span<const std::uint32_t> reversed_index, std::span<float> x,
                          std::span<float> y) {
    sobol_2d_grid_loop(seeds, reversed_index, x, y);
}
#endif

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target("avx512f,avx512vl,avx512bw,avx512dq,prefer-vector-width=512"))) void
sobol_2d_grid_avx512(const SobolSeedArrays& seeds, std::span<const std::uint32_t> reversed_index,
                     std::span<float> x, std::span<float> y) {
    sobol_2d_grid_loop(seeds, reversed_index, x, y);
}

bool has_avx512() {
    static const bool has =
        __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
    return has;
}
#endif

}  // namespace

void scrambled_sobol_2d_grid(const SobolSeedArrays& seeds,
                             std::span<const std::uint32_t> reversed_index, std::span<float> x,
                             std::span<float> y) {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
    if (has_avx512()) return sobol_2d_grid_avx512(seeds, reversed_index, x, y);
#endif
#if defined(__x86_64__) && defined(__GNUC__)
    sobol_2d_grid_cloned(seeds, reversed_index, x, y);
#else
    sobol_2d_grid_loop(seeds, reversed_index, x, y);
#endif
}

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void scrambled_sobol_upper_grid(const SobolSeedArrays& partner, const SobolSeedArrays& seeds,
                                std::span<const std::uint32_t> reversed_index, std::span<float> x,
                                std::span<float> y) {
    fill_grid(partner.shuffle, seeds, reversed_index, x, y,
              [](std::uint32_t r, std::uint32_t shuffle, std::uint32_t sx, std::uint32_t sy,
                 float& out_x, float& out_y) {
                  const std::uint32_t z = laine_karras_permutation(r, shuffle);
                  out_x = upper_coordinate(k_reversed_sobol2, z, sx);
                  out_y = upper_coordinate(k_reversed_sobol3, z, sy);
              });
}

PixelStream::PixelStream(SamplerKind kind, std::uint64_t seed, std::uint32_t pixel)
    : m_kind(kind),
      m_seed(seed),
      m_pixel(pixel),
      m_pixel_key(mix64(seed ^ mix64(pixel + 0x9e3779b97f4a7c15ull))) {}

void PixelStream::fill_next() {
    m_pairs[m_filled] = sobol_seeds(m_pixel_key + 0x632be59bd9b4e019ull * (m_filled + 1));
    ++m_filled;
}

PixelSampler::PixelSampler(PixelStream& stream, std::uint32_t sample_index)
    : m_stream(&stream), m_sample(sample_index), m_reversed_sample(reverse_bits(sample_index)) {
    if (stream.kind() == SamplerKind::independent) {
        m_rng.emplace(stream.seed(), stream.pixel(), sample_index);
    }
}

Vec2 PixelSampler::next_2d_past_sobol() {
    // The independent sampler's Rng is started with the sampler. Sobol' streams' deep dimensions
    // get an Rng of their own, started on first use (pairs are drawn in order, so that is pair
    // k_sobol_pairs).
    if (!m_rng) {
        m_rng.emplace(m_stream->seed(), m_stream->pixel(), 0x8000000000000000ull | m_sample);
    }
    return uniform_pair();
}

std::array<Vec2, 2> PixelSampler::next_4d() {
    if (!sobol_ahead(2)) {
        const Vec2 first = next_2d();
        return {first, next_2d()};
    }
    // Dimensions 0 and 1 exactly as next_2d draws them, then 2 and 3 joined to them.
    const std::uint32_t partner = m_pair;
    const Vec2 first = next_2d();
    return {first, next_2d_joined(partner)};
}

Vec2 PixelSampler::next_2d_joined(std::uint32_t partner) {
    if (!sobol_ahead(1) || partner >= m_pair) return next_2d();
    const std::uint32_t shuffle = m_stream->pair_seeds(partner).shuffle;
    return scrambled_sobol_upper_reversed(m_reversed_sample, shuffle,
                                          m_stream->pair_seeds(m_pair++));
}

}  // namespace radbake::whitted
