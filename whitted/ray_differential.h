#pragma once
// Ray differentials (Igehy 1999; pbrt-v4 section 10.1): two offset rays, one pixel to the right
// and one pixel down from a camera ray, followed through mirrors and glass; where they meet the
// tangent plane of a hit they give the pixel's footprint in texture space (docs/textures.md).
#include <optional>

#include "mesh/math.h"
#include "mesh/scene.h"
#include "mesh/texture.h"
#include "whitted/camera.h"

namespace radbake::whitted {

struct RayDifferential {
    bool valid = false;  ///< false: no footprint is known (after a diffuse bounce, a gather ray)
    Point3 origin_x = Point3::Zero(), origin_y = Point3::Zero();
    Vec3 direction_x = Vec3::Zero(), direction_y = Vec3::Zero();  ///< not necessarily unit
};

/// The offset rays of the camera ray through film point (px, py): through (px + 1, py) and
/// (px, py + 1), with the same lens sample (for a thin lens they meet the main ray on the focal
/// plane, so the footprint shrinks there, as the pixel's does).
RayDifferential camera_differential(const Camera& camera, float px, float py, const Vec2& u_lens);

/// Where the offset rays meet the plane through `p` with unit normal `n`.
struct OffsetPoints {
    Point3 x, y;
};
std::optional<OffsetPoints> offset_points(const RayDifferential& d, const Point3& p, const Vec3& n);

/// The differential after a mirror bounce at `p` (normal `n`, either side): each offset ray
/// restarts at its own tangent-plane point and reflects about the same normal. Exact for flat
/// mirrors; on curved ones it leaves out the normal's change over the footprint (pbrt's dn/dx
/// term), so a convex mirror's footprint is underestimated: the approximation of
/// docs/textures.md. Invalid when the offset rays miss the plane.
RayDifferential reflect_differential(const RayDifferential& d, const Point3& p, const Vec3& n);
/// The same for refraction into the other side with eta = n_t / n_i (the same normal for all
/// three rays); invalid under total internal reflection of an offset ray.
RayDifferential refract_differential(const RayDifferential& d, const Point3& p, const Vec3& n,
                                     float eta);

/// Texture coordinates and footprint at point `p` of triangle `t` of `mesh` (which has uvs),
/// with the offset points where known.
mesh::UvFootprint triangle_footprint(const mesh::TriangleMesh& mesh, std::size_t t, const Point3& p,
                                     const std::optional<OffsetPoints>& offsets);
/// The same on a sphere (latitude-longitude, mesh::sphere_uv); the u difference is taken across
/// the seam the short way.
mesh::UvFootprint sphere_footprint(const mesh::Sphere& sphere, const Point3& p,
                                   const std::optional<OffsetPoints>& offsets);

}  // namespace radbake::whitted
