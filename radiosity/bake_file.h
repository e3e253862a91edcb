#pragma once
// bake.bin: the renderer's data file, a little-endian binary format with a magic, a version and
// a checksum (layout in docs/bake-format.md).
#include <cstdint>
#include <filesystem>

#include "radiosity/bake.h"

namespace radbake::radiosity {

inline constexpr char k_bake_magic[8] = {'R', 'A', 'D', 'B', 'A', 'K', 'E', '\0'};
inline constexpr std::uint32_t k_bake_version = 2;  ///< 2: the true FNV-1a checksum

/// Writes `bake` (scene hash, patch mesh, per-unknown radiosity and indirect radiosity, shading
/// vertices and their radiance) to `file`, atomically. The same bake gives the same bytes.
void write_bake_file(const Bake& bake, const std::filesystem::path& file);

/// Reads a file written by write_bake_file. Throws InputError naming the file when it is missing,
/// has another magic or version, is truncated, has inconsistent sizes, a bad checksum or a value
/// that is not finite.
Bake read_bake_file(const std::filesystem::path& file);

}  // namespace radbake::radiosity
