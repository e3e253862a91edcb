#pragma once
#include "mesh/scene.h"
#include "radiosity/ray_scene.h"

namespace radbake::whitted {

/// Perspective pinhole camera of docs/design.md: fov_y is the vertical field of view, pixel
/// (x, y) grows right and down, and the image plane point (px, py) is in pixel units
/// (pixel (i, j) covers [i, i+1) x [j, j+1); its centre is (i + 0.5, j + 0.5)).
class PinholeCamera {
public:
    explicit PinholeCamera(const mesh::Camera& camera);

    /// Primary ray through image-plane point (px, py); the direction is unit length.
    radiosity::Ray generate_ray(float px, float py) const;

    int width() const { return m_width; }
    int height() const { return m_height; }
    const Vec3& forward() const { return m_forward; }

private:
    Point3 m_position;
    Vec3 m_forward, m_right, m_up;
    float m_tan_half_fov_y;
    /// Screen coordinate per pixel along x and y: 2 aspect tan(fov_y / 2) / width and
    /// 2 tan(fov_y / 2) / height.
    float m_screen_per_pixel_x = 0.0f, m_screen_per_pixel_y = 0.0f;
    int m_width, m_height;
};

}  // namespace radbake::whitted
