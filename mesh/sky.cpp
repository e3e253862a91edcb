#include "mesh/sky.h"

#include <algorithm>
#include <cmath>

namespace radbake::mesh {
namespace {

/// Right-handed rotation about +y by `degrees`: (x, z) -> (x cos + z sin, -x sin + z cos).
Vec3 rotate_y(const Vec3& v, float degrees) {
    if (degrees == 0.0f) return v;
    const float radians = degrees * (k_pi / 180.0f);
    const float c = std::cos(radians), s = std::sin(radians);
    return Vec3(c * v.x() + s * v.z(), v.y(), -s * v.x() + c * v.z());
}

}  // namespace

Vec3 Sky::local_from_world(const Vec3& world) const { return rotate_y(world, -rotate_y_degrees); }
Vec3 Sky::world_from_local(const Vec3& local) const { return rotate_y(local, rotate_y_degrees); }

Rgb Sky::radiance_from(const Vec3& direction) const {
    switch (kind) {
        case Kind::none:
            return Rgb::Zero();
        case Kind::constant:
            return radiance * scale;
        case Kind::map: {
            const Vec2 uv = sky_uv_from_direction(local_from_world(direction));
            const Eigen::Vector2i p = sky_pixel_from_uv(uv, map.width, map.height);
            return map.at(p.x(), p.y()) * scale;
        }
    }
    return Rgb::Zero();
}

Vec2 sky_uv_from_direction(const Vec3& d) {
    float u = std::atan2(d.x(), -d.z()) * (0.5f * k_inv_pi);
    if (u < 0.0f) u += 1.0f;
    if (u >= 1.0f) u = 0.0f;  // -tiny + 1 rounds to 1
    const float v = std::acos(std::clamp(d.y(), -1.0f, 1.0f)) * k_inv_pi;
    return Vec2(u, v);
}

Vec3 sky_direction_from_uv(const Vec2& uv) {
    const float theta = k_pi * uv.y(), phi = 2.0f * k_pi * uv.x();
    const float sin_theta = std::sin(theta);
    return Vec3(std::sin(phi) * sin_theta, std::cos(theta), -std::cos(phi) * sin_theta);
}

Eigen::Vector2i sky_pixel_from_uv(const Vec2& uv, int width, int height) {
    const int x = std::clamp(static_cast<int>(uv.x() * static_cast<float>(width)), 0, width - 1);
    const int y = std::clamp(static_cast<int>(uv.y() * static_cast<float>(height)), 0, height - 1);
    return {x, y};
}

}  // namespace radbake::mesh
