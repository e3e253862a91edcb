#pragma once
// Sample values for the path tracer. Each value depends only on (seed, pixel, sample index,
// dimension), never on thread or order, so images are the same bytes for any thread count.
#include <array>
#include <cstdint>
#include <optional>

#include "mesh/math.h"
#include "mesh/random.h"
#include "whitted/render_options.h"

namespace radbake::whitted {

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
/// The same point from the seeds and the bit-reversed index, for callers that reuse both.
Vec2 scrambled_sobol_2d_reversed(std::uint32_t reversed_index, const SobolSeeds& seeds);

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
    Vec2 next_2d();
    /// Next single value in [0, 1) (uses up one dimension pair).
    float next_1d() { return next_2d().x(); }
    /// The next two pairs as one 4D point: Sobol' dimensions 0 to 3 at the pair's shuffled
    /// index, each Owen-scrambled, so that the four values together are stratified (a camera
    /// sample's film offset and lens point: a defocused pixel integrates over both). Uses up two
    /// dimension pairs; past the Sobol' pairs, or with the independent sampler, two plain pairs.
    std::array<Vec2, 2> next_4d();

private:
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

/// The first draw of every pixel sample in both renderers. With a lens, one 4D point
/// (next_4d); without, the film offset alone and the lens centre, so pinhole and orthographic
/// renders keep their streams.
inline CameraSample camera_sample(PixelSampler& sampler, bool lens) {
    if (!lens) return {sampler.next_2d(), Vec2(0.5f, 0.5f)};
    const std::array<Vec2, 2> u = sampler.next_4d();
    return {u[0], u[1]};
}

}  // namespace radbake::whitted
