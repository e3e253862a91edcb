#pragma once
// Sample values for the path tracer. Each value depends only on (seed, pixel, sample index,
// dimension), never on thread or order, so images are the same bytes for any thread count.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "mesh/math.h"
#include "mesh/random.h"
#include "whitted/render_options.h"

namespace radbake::whitted {

namespace detail {
// The sampler's bit tricks, inline because every bounce of every path draws through them.

constexpr std::uint32_t reverse_bits(std::uint32_t x) {
    x = __builtin_bswap32(x);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    return ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
}

/// reverse_bits(sobol_dimension1(index)) by five shift-and-XOR steps, with no tables, so that
/// loops over many samples vectorise. Sobol's second generator matrix is Pascal's triangle mod 2:
/// read as a polynomial in t with index bit k the coefficient of t^k, the reversed output is the
/// index polynomial at t = 1 + s. Over GF(2), (1 + s)^(2^b) = 1 + s^(2^b), so each level b folds
/// the upper half of every 2^(b+1)-bit block onto its lower half.
constexpr std::uint32_t reversed_sobol1(std::uint32_t index) {
    index ^= (index >> 1) & 0x55555555u;
    index ^= (index >> 2) & 0x33333333u;
    index ^= (index >> 4) & 0x0f0f0f0fu;
    index ^= (index >> 8) & 0x00ff00ffu;
    index ^= (index >> 16) & 0x0000ffffu;
    return index;
}

/// Laine and Karras (2011): a hash in which each bit depends only on the bits below it, so on
/// bit-reversed values it acts as an Owen scramble (Burley 2020, listing 1).
inline std::uint32_t laine_karras_permutation(std::uint32_t x, std::uint32_t seed) {
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

inline float to_unit_float(std::uint32_t x) { return static_cast<float>(x >> 8) * 0x1p-24f; }

/// A pair's shuffled index from the bit-reversed sample index: an Owen scramble of the index by
/// seed_shuffle, which keeps every power-of-two prefix a (0, k, 2)-net while decorrelating
/// dimension pairs from each other (Burley 2020, section 4).
inline std::uint32_t shuffled_index(std::uint32_t reversed_index, std::uint32_t seed_shuffle) {
    return reverse_bits(laine_karras_permutation(reversed_index, seed_shuffle));
}
/// x of a pair's point: van der Corput of the shuffled index (bit reversal), Owen-scrambled by
/// seed_x. owen_scramble(sobol_dimension0(shuffled), seed_x) with the reversals that cancel
/// taken out.
inline std::uint32_t scrambled_x(std::uint32_t shuffled, std::uint32_t seed_x) {
    return reverse_bits(laine_karras_permutation(shuffled, seed_x));
}
/// y of a pair's point: Sobol's second dimension of the shuffled index, Owen-scrambled by
/// seed_y; owen_scramble(sobol_dimension1(shuffled), seed_y).
inline std::uint32_t scrambled_y(std::uint32_t shuffled, std::uint32_t seed_y) {
    return reverse_bits(laine_karras_permutation(reversed_sobol1(shuffled), seed_y));
}

}  // namespace detail

/// Sobol' (0,2)-sequence, first two dimensions, as 32-bit fixed point in [0, 2^32):
/// dimension 0 is van der Corput (bit reversal), dimension 1 Sobol's second generator matrix.
std::uint32_t sobol_dimension0(std::uint32_t index);
std::uint32_t sobol_dimension1(std::uint32_t index);
/// Dimensions 2 and 3 of the Sobol' sequence, from Joe and Kuo's direction numbers (their
/// dimensions 3 and 4: s = 2, a = 1, m = 1, 3 and s = 3, a = 1, m = 1, 3, 1). With dimensions 0
/// and 1 they make the 4D points of a camera sample (film offset and lens point) one net.
std::uint32_t sobol_dimension2(std::uint32_t index);
std::uint32_t sobol_dimension3(std::uint32_t index);

/// Owen scrambling of a 32-bit fixed-point value by a hash keyed by `seed` (Burley 2020,
/// "Practical Hash-based Owen Scrambling", nested_uniform_scramble with the Laine-Karras hash).
std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed);

/// The three 32-bit scramble seeds of one scrambled Sobol' stream: the index shuffle and the
/// two coordinates' Owen scrambles.
struct SobolSeeds {
    std::uint32_t shuffle = 0, x = 0, y = 0;
};

/// The seeds scrambled_sobol_2d derives from a 64-bit stream key.
SobolSeeds sobol_seeds(std::uint64_t seed);

/// Point `index` of the Owen-scrambled, index-shuffled Sobol (0,2)-sequence keyed by `seed`, in
/// [0, 1)^2. For a fixed seed the first 2^k indices form a (0, k, 2)-net.
Vec2 scrambled_sobol_2d(std::uint32_t index, std::uint64_t seed);
/// x of scrambled_sobol_2d_reversed alone.
inline float scrambled_sobol_x_reversed(std::uint32_t reversed_index, const SobolSeeds& seeds) {
    using namespace detail;
    return to_unit_float(scrambled_x(shuffled_index(reversed_index, seeds.shuffle), seeds.x));
}

/// The same point from the seeds and the bit-reversed index, for callers that reuse both.
inline Vec2 scrambled_sobol_2d_reversed(std::uint32_t reversed_index, const SobolSeeds& seeds) {
    using namespace detail;
    const std::uint32_t shuffled = shuffled_index(reversed_index, seeds.shuffle);
    return Vec2(to_unit_float(scrambled_x(shuffled, seeds.x)),
                to_unit_float(scrambled_y(shuffled, seeds.y)));
}

/// Dimensions 2 and 3 of the 4D Owen-scrambled Sobol' point whose dimensions 0 and 1 are the
/// pair at the same bit-reversed index with shuffle seed `partner_shuffle`: Sobol's dimensions 2
/// and 3 at that shuffled index, scrambled by `seeds`' x and y (its shuffle is not used).
/// With that pair they are one 4D point, stratified in all four dimensions together.
Vec2 scrambled_sobol_upper_reversed(std::uint32_t reversed_index, std::uint32_t partner_shuffle,
                                    const SobolSeeds& seeds);

/// The seeds of one dimension pair for many pixels, as arrays (one entry per pixel).
struct SobolSeedArrays {
    std::vector<std::uint32_t> shuffle, x, y;
    void resize(std::size_t n) {
        shuffle.resize(n);
        x.resize(n);
        y.resize(n);
    }
};

/// scrambled_sobol_2d_reversed for every pixel at several samples: (x, y)[s * pixels + p], with
/// pixels = seeds.x.size(), is the point of bit-reversed sample index reversed_index[s] with the
/// seeds of pixel p. Integer arithmetic over arrays, which the compiler turns into vector
/// instructions; the values are the same bits as one point at a time.
void scrambled_sobol_2d_grid(const SobolSeedArrays& seeds,
                             std::span<const std::uint32_t> reversed_index, std::span<float> x,
                             std::span<float> y);

/// scrambled_sobol_upper_reversed for the same layout as scrambled_sobol_2d_grid: each pixel's
/// point with the shuffle seed of its `partner` pair and the scrambles of its `seeds`.
void scrambled_sobol_upper_grid(const SobolSeedArrays& partner, const SobolSeedArrays& seeds,
                                std::span<const std::uint32_t> reversed_index, std::span<float> x,
                                std::span<float> y);

/// The sample-independent part of one pixel's random numbers: its key and, for the Sobol'
/// sampler, the scramble seeds of its Sobol' dimension pairs, hashed on first use. All samples
/// of a pixel share one (hashing the seeds per sample took 6% of the render time). Not for
/// sharing between threads: pair_seeds fills the table as it goes.
class PixelStream {
public:
    /// Dimension pairs past this count come from Rng (low discrepancy matters little there).
    static constexpr std::uint32_t k_sobol_pairs = 32;

    PixelStream(SamplerKind kind, std::uint64_t seed, std::uint32_t pixel);

    SamplerKind kind() const { return m_kind; }
    std::uint64_t seed() const { return m_seed; }
    std::uint32_t pixel() const { return m_pixel; }
    /// Seeds of dimension pair `pair` < k_sobol_pairs (Sobol' sampler only).
    const SobolSeeds& pair_seeds(std::uint32_t pair) {
        while (m_filled <= pair) fill_next();
        return m_pairs[pair];
    }

private:
    void fill_next();

    SamplerKind m_kind;
    std::uint64_t m_seed;
    std::uint32_t m_pixel;
    std::uint64_t m_pixel_key;
    std::uint32_t m_filled = 0;  ///< pairs [0, m_filled) of m_pairs are computed
    std::array<SobolSeeds, k_sobol_pairs> m_pairs;
};

/// The random numbers of one pixel sample, drawn as successive dimension pairs. It refers to its
/// PixelStream, which must outlive it.
class PixelSampler {
public:
    PixelSampler(PixelStream& stream, std::uint32_t sample_index);

    /// Next pair of values in [0, 1)^2.
    Vec2 next_2d() {
        if (sobol_ahead(1)) {
            return scrambled_sobol_2d_reversed(m_reversed_sample, m_stream->pair_seeds(m_pair++));
        }
        ++m_pair;
        return next_2d_past_sobol();
    }
    /// Next single value in [0, 1): next_2d().x(), without computing the y it drops.
    float next_1d() {
        if (sobol_ahead(1)) {
            return scrambled_sobol_x_reversed(m_reversed_sample, m_stream->pair_seeds(m_pair++));
        }
        return next_2d().x();
    }
    /// The next two pairs as one 4D point: Sobol' dimensions 0 to 3 at the pair's shuffled
    /// index, each Owen-scrambled, so that the four values together are stratified (a camera
    /// sample's film offset and lens point: a defocused pixel integrates over both). Uses up two
    /// dimension pairs; past the Sobol' pairs, or with the independent sampler, two plain pairs.
    std::array<Vec2, 2> next_4d();
    /// The next pair joined to the earlier pair `partner` as one 4D point: dimensions 2 and 3
    /// at `partner`'s shuffled index (scrambled_sobol_upper_reversed), so that the two pairs
    /// are stratified together, as next_4d's are. Past the Sobol' pairs, or with the independent
    /// sampler, next_2d(). Uses up one pair.
    Vec2 next_2d_joined(std::uint32_t partner);

    /// For callers that draw many samples' numbers at once (scrambled_sobol_2d_grid): whether
    /// the next `pairs` pairs are all Sobol' pairs, whose values depend only on their seeds and
    /// the sample index.
    bool sobol_ahead(std::uint32_t pairs) const {
        return m_stream->kind() == SamplerKind::sobol &&
               m_pair + pairs <= PixelStream::k_sobol_pairs;
    }
    /// The pair the next draw uses.
    std::uint32_t pair_index() const { return m_pair; }
    /// Uses up `pairs` Sobol' pairs whose values were drawn elsewhere.
    void skip(std::uint32_t pairs) { m_pair += pairs; }

private:
    /// next_2d with the independent sampler, or past the Sobol' pairs.
    Vec2 next_2d_past_sobol();
    Vec2 uniform_pair() {
        const float a = m_rng->uniform();
        return Vec2(a, m_rng->uniform());
    }

    PixelStream* m_stream;
    std::uint32_t m_sample;
    std::uint32_t m_reversed_sample;
    std::uint32_t m_pair = 0;
    std::optional<Rng> m_rng;  ///< started only when needed: it costs several hashes
};

/// Where a camera ray starts: its offset in the pixel, in [0, 1)^2, and its lens point.
struct CameraSample {
    Vec2 film;
    Vec2 lens;
};

/// The lens point of a camera sample without a lens draw.
inline Vec2 lens_centre() { return Vec2(0.5f, 0.5f); }

/// The first draw of every pixel sample in both renderers. With a lens, one 4D point
/// (next_4d); without, the film offset alone and the lens centre, so pinhole and orthographic
/// renders keep their streams.
inline CameraSample camera_sample(PixelSampler& sampler, bool lens) {
    if (!lens) return {sampler.next_2d(), lens_centre()};
    const std::array<Vec2, 2> u = sampler.next_4d();
    return {u[0], u[1]};
}

}  // namespace radbake::whitted
