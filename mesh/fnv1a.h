#pragma once
// 64-bit FNV-1a (Fowler, Noll and Vo; offset basis 14695981039346656037, prime 1099511628211),
// shared by every layer (namespace radbake): the scene's content hash and bake.bin's checksum.
// Stable across runs and machines; not a cryptographic hash.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace radbake {

struct Fnv1a64 {
    static constexpr std::uint64_t k_offset_basis = 14695981039346656037ull;
    static constexpr std::uint64_t k_prime = 1099511628211ull;

    std::uint64_t value = k_offset_basis;

    void bytes(const void* data, std::size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < n; ++i) {
            value ^= p[i];
            value *= k_prime;
        }
    }
};

/// FNV-1a 64 of `n` bytes.
inline std::uint64_t fnv1a64(const void* data, std::size_t n) {
    Fnv1a64 h;
    h.bytes(data, n);
    return h.value;
}

/// A 64-bit hash as bake.json, checkpoints and glTF extras write it: 16 lowercase hex digits.
inline std::string hash_text(std::uint64_t hash) {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
    return text;
}

}  // namespace radbake
