#pragma once
// Wavefront OBJ geometry and MTL materials, our own parser so every error names its line.
// Supported: v (3, 4 or 6/7 numbers: w and vertex colours are ignored), vt, vn, f with the
// v, v/vt, v//vn, v/vt/vn forms and negative (relative) indices, usemtl per face, mtllib,
// o/g/s/l/p (ignored), `#` comments. Free-form geometry (curves, surfaces) is an error.
#include <filesystem>
#include <string>
#include <vector>

#include "mesh/model_reader.h"
#include "mesh/scene.h"

namespace radbake::mesh {

/// Reads an OBJ file. Throws InputError "file.obj:line: ..." on a malformed line, an index out
/// of range or a non-finite coordinate.
PolygonModel read_obj(const std::filesystem::path& path);

/// One `newmtl` block turned into a radbake material (see read_mtl).
struct MtlMaterial {
    Material material;  ///< material.name is the MTL name
    int line = 0;       ///< line of its `newmtl`
    /// `map_Kd` / `map_Ke` texture files (relative to the MTL file's folder, resolved), empty
    /// when absent, with their lines and `-clamp on` (else the wrap mode is repeat). The loader
    /// reads them; Kd (Ke), when given, becomes the map's scale, else the scale is 1.
    std::filesystem::path map_kd, map_ke;
    int map_kd_line = 0, map_ke_line = 0;
    bool map_kd_clamp = false, map_ke_clamp = false;
    bool has_kd = false, has_ke = false;
};

/// Reads an MTL file and converts each material: Kd -> diffuse reflectance (0.8 grey if absent),
/// Ke -> emitted radiance, illum 3 or 5 -> mirror with Ks as reflectance (1 if absent),
/// illum 4, 6 or 7, or d < 1 (Tr > 0) with Ni -> dielectric with ior Ni (1.5 if absent).
/// Throws InputError "file.mtl:line: ..." on malformed lines and on values outside the ranges
/// of docs/scene-format.md (diffuse Kd in [0, 1), mirror Ks in [0, 1], Ke >= 0, Ni > 0).
std::vector<MtlMaterial> read_mtl(const std::filesystem::path& path);

}  // namespace radbake::mesh
