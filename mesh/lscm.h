#pragma once
// Least-squares conformal maps (Lévy et al. 2002) of one chart, through CGAL's Surface Mesh
// Parameterization package; CGAL stays in lscm.cpp.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mesh/math.h"

namespace radbake::mesh {

/// Flattens the triangle patch (`positions`, counter-clockwise `triangles` indexing them) with
/// LSCM, two border vertices pinned. Returns one (u, v) per position, in an arbitrary scale and
/// rotation; empty when the patch is not a topological disk (one border loop, Euler
/// characteristic 1, every position used) or CGAL's solver fails.
std::vector<Vec2> lscm_unwrap(std::span<const Point3> positions,
                              std::span<const std::array<std::uint32_t, 3>> triangles);

}  // namespace radbake::mesh
