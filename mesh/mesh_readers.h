#pragma once
// PLY (ascii and binary, through OpenMesh) and OFF (our own line-based parser, so errors name
// the line) model readers.
#include <filesystem>

#include "mesh/model_reader.h"

namespace radbake::mesh {

/// Reads a PLY file with OpenMesh into polygons. OpenMesh refuses faces it cannot add to a
/// manifold polygon mesh (non-manifold edges, repeated corners); their number is compared with
/// the header's face count and reported in PolygonModel::dropped_faces.
/// Throws InputError "file.ply: ..." (PLY errors from OpenMesh carry no line number).
PolygonModel read_ply(const std::filesystem::path& path);

/// Reads an ASCII OFF file (optional OFF/COFF/NOFF/CNOFF/STOFF header; one vertex or face per
/// line; 0-based indices; per-vertex and per-face colours ignored). Throws InputError
/// "file.off:line: ..." on malformed lines, counts that do not match, indices out of range.
PolygonModel read_off(const std::filesystem::path& path);

}  // namespace radbake::mesh
