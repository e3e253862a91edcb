#pragma once
// Counter-based randomness, shared by every layer (namespace radbake): a generator is keyed by
// (seed, stream, index), e.g. (seed, pixel, sample), so results do not depend on which thread
// draws them or in what order.
#include <cstdint>

namespace radbake {

/// SplitMix64's finaliser: a bijective 64-bit mix (Steele, Lea and Flood 2014).
constexpr std::uint64_t mix64(std::uint64_t x) {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ull;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebull;
    x ^= x >> 31;
    return x;
}

constexpr std::uint64_t hash_key(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0) {
    return mix64(a ^ mix64(b + 0x9e3779b97f4a7c15ull) ^ mix64(c + 0x632be59bd9b4e019ull));
}

/// PCG32 (O'Neill 2014, XSH-RR output) started from a hashed key.
class Rng {
public:
    explicit Rng(std::uint64_t seed, std::uint64_t stream = 0, std::uint64_t index = 0)
        : m_state(0), m_inc((hash_key(stream, seed) << 1u) | 1u) {
        next_u32();
        m_state += hash_key(seed, stream, index);
        next_u32();
    }

    std::uint32_t next_u32() {
        const std::uint64_t old = m_state;
        m_state = old * 6364136223846793005ull + m_inc;
        const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
        const auto rot = static_cast<std::uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
    }

    /// Uniform in [0, 1), 24 random bits.
    float uniform() { return static_cast<float>(next_u32() >> 8) * 0x1p-24f; }
    /// Uniform in [0, 1), 53 random bits.
    double uniform_double() {
        const std::uint64_t hi = next_u32() >> 5, lo = next_u32() >> 6;
        return static_cast<double>((hi << 26) | lo) * 0x1p-53;
    }

private:
    std::uint64_t m_state;
    std::uint64_t m_inc;
};

}  // namespace radbake
