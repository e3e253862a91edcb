#pragma once
// The bake's files for people and other tools (the renderer's own file is bake_file.h):
// radiosity.vtp (VTK), baked.ply (vertex colours), bake.json (report). Units and arrays:
// docs/bake-format.md. Each is written atomically.
#include <filesystem>

#include "radiosity/bake.h"

namespace radbake::radiosity {

/// VTK XML PolyData, binary, zlib-compressed: the patches as triangles on the shading vertices,
/// with cell arrays radiosity, radiosity_back, radiance, radiance_back, emission, reflectance,
/// area, patch_id, material (plus field data material_names) and point arrays radiance,
/// radiance_back, indirect_radiance.
void write_vtp(const Bake& bake, const std::filesystem::path& file);

/// Binary little-endian PLY of the shading vertices and patches: per vertex x, y, z, linear front
/// radiance radiance_r/g/b (W sr^-1 m^-2) and 8-bit sRGB red/green/blue of that radiance clamped
/// to [0, 1].
void write_ply(const Bake& bake, const std::filesystem::path& file);

/// The bake report: scene path and hash, options, counts, rays, nonzeros, memory, solver
/// iterations, residual history, energy balance and wall time of each phase.
void write_bake_json(const Bake& bake, const std::filesystem::path& file);

}  // namespace radbake::radiosity
