#pragma once
// Light arriving from infinitely far away: what a ray that leaves the scene sees (docs/sky.md).
#include <filesystem>

#include "mesh/image.h"
#include "mesh/math.h"

namespace radbake::mesh {

/// The sky of a scene: none, a constant radiance, or an equirectangular radiance map.
/// Directions point from the scene towards the sky. The map uses the latitude-longitude
/// convention of Mitsuba 3's `envmap` emitter with y up (sky_uv_from_direction); the map is
/// turned by rotate_y_degrees about +y (a feature at local direction d appears at world
/// direction R_y(rotate_y) d, right-handed) and its values are multiplied by `scale`.
struct Sky {
    enum class Kind { none, constant, map };
    Kind kind = Kind::none;
    Rgb radiance = Rgb::Zero();  ///< constant: L (W sr^-1 m^-2), before `scale`
    Image map;                   ///< map: linear radiance, row 0 at the top (the zenith)
    std::filesystem::path file;  ///< map: where it was read from
    float rotate_y_degrees = 0.0f;
    float scale = 1.0f;

    bool present() const { return kind != Kind::none; }
    /// Radiance arriving from the sky along the unit world direction `direction` (pointing
    /// away from the scene), scale included; zero without a sky. Maps are looked up by nearest
    /// pixel (piecewise constant), so the path tracer can sample them exactly.
    Rgb radiance_from(const Vec3& direction) const;
    /// The map's local frame from world directions (the inverse rotation about y) and back.
    Vec3 local_from_world(const Vec3& world) const;
    Vec3 world_from_local(const Vec3& local) const;
};

/// Mitsuba 3 `envmap`: for a unit local direction d, u = atan2(d.x, -d.z) / (2 pi) wrapped
/// into [0, 1), v = acos(d.y) / pi. u = 0 looks along -z, u = 1/4 along +x; v = 0 is the
/// zenith (+y), v = 1 the nadir.
Vec2 sky_uv_from_direction(const Vec3& local);
/// The inverse: theta = pi v, phi = 2 pi u, d = (sin phi sin theta, cos theta,
/// -cos phi sin theta).
Vec3 sky_direction_from_uv(const Vec2& uv);
/// Pixel (column, row) of `uv` in a width x height map: floor(u W), floor(v H), clamped.
Eigen::Vector2i sky_pixel_from_uv(const Vec2& uv, int width, int height);

}  // namespace radbake::mesh
