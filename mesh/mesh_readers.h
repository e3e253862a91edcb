#pragma once
// PLY (ascii and binary, through OpenMesh) and OFF (our own line-based parser, so errors name
// the line) model readers.
#include <filesystem>

#include "mesh/model_reader.h"

namespace radbake::mesh {

/// Reads a PLY file (ascii or binary) with OpenMesh's reader into polygons, faces exactly as
/// written (non-manifold faces included). Throws InputError "file.ply: ..." naming the face for
/// an index out of range (binary PLY has no lines, so errors name the element instead).
PolygonModel read_ply(const std::filesystem::path& path);

/// Reads an ASCII OFF file (optional OFF/COFF/NOFF/CNOFF/STOFF header; one vertex or face per
/// line; 0-based indices; per-vertex and per-face colours ignored). Throws InputError
/// "file.off:line: ..." on malformed lines, counts that do not match, indices out of range.
PolygonModel read_off(const std::filesystem::path& path);

}  // namespace radbake::mesh
