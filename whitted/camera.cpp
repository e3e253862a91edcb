#include "whitted/camera.h"

#include <cmath>

#include "mesh/errors.h"

namespace radbake::whitted {

PinholeCamera::PinholeCamera(const mesh::Camera& camera)
    : m_position(camera.position), m_width(camera.width), m_height(camera.height) {
    const Vec3 forward = camera.look_at - camera.position;
    if (forward.squaredNorm() == 0.0f) throw InputError("camera: look_at equals position");
    m_forward = forward.normalized();
    const Vec3 right = m_forward.cross(camera.up);
    if (right.squaredNorm() < 1e-12f) throw InputError("camera: up is parallel to the view");
    m_right = right.normalized();
    m_up = m_right.cross(m_forward);
    if (!(camera.fov_y_degrees > 0.0f && camera.fov_y_degrees < 180.0f)) {
        throw InputError("camera: fov_y must be in (0, 180) degrees");
    }
    if (camera.width <= 0 || camera.height <= 0) throw InputError("camera: empty image size");
    m_tan_half_fov_y = std::tan(0.5f * camera.fov_y_degrees * k_pi / 180.0f);
    const float aspect = static_cast<float>(m_width) / static_cast<float>(m_height);
    m_screen_per_pixel_x = 2.0f * aspect * m_tan_half_fov_y / static_cast<float>(m_width);
    m_screen_per_pixel_y = 2.0f * m_tan_half_fov_y / static_cast<float>(m_height);
}

radiosity::Ray PinholeCamera::generate_ray(float px, float py) const {
    // Screen coordinates in [-aspect, aspect] x [-1, 1] times tan(fov_y / 2), y up.
    const float sx = px * m_screen_per_pixel_x - 0.5f * m_width * m_screen_per_pixel_x;
    const float sy = 0.5f * m_height * m_screen_per_pixel_y - py * m_screen_per_pixel_y;
    radiosity::Ray ray;
    ray.origin = m_position;
    ray.direction = unit_vector(m_forward + sx * m_right + sy * m_up);
    return ray;
}

}  // namespace radbake::whitted
