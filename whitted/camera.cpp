#include "whitted/camera.h"

#include <cmath>

#include "mesh/errors.h"
#include "mesh/sampling.h"

namespace radbake::whitted {

Camera::Camera(const mesh::Camera& camera)
    : m_type(camera.type),
      m_position(camera.position),
      m_width(camera.width),
      m_height(camera.height) {
    const Vec3 forward = camera.look_at - camera.position;
    if (forward.squaredNorm() == 0.0f) throw InputError("camera: look_at equals position");
    m_forward = forward.normalized();
    const Vec3 right = m_forward.cross(camera.up);
    if (right.squaredNorm() < 1e-12f) throw InputError("camera: up is parallel to the view");
    m_right = right.normalized();
    m_up = m_right.cross(m_forward);
    if (camera.width <= 0 || camera.height <= 0) throw InputError("camera: empty image size");
    const float aspect = static_cast<float>(m_width) / static_cast<float>(m_height);
    if (m_type == mesh::CameraType::orthographic) {
        if (!(camera.view_height > 0.0f)) throw InputError("camera: view_height must be positive");
        m_film_per_pixel_x = camera.view_height / static_cast<float>(m_height);
        m_film_per_pixel_y = m_film_per_pixel_x;
        return;
    }
    if (!(camera.fov_y_degrees > 0.0f && camera.fov_y_degrees < 180.0f)) {
        throw InputError("camera: fov_y must be in (0, 180) degrees");
    }
    const float tan_half_fov_y = std::tan(0.5f * camera.fov_y_degrees * k_pi / 180.0f);
    m_film_per_pixel_x = 2.0f * aspect * tan_half_fov_y / static_cast<float>(m_width);
    m_film_per_pixel_y = 2.0f * tan_half_fov_y / static_cast<float>(m_height);
    if (m_type == mesh::CameraType::thin_lens) {
        if (!(camera.aperture_radius >= 0.0f)) {
            throw InputError("camera: aperture_radius must be zero or more");
        }
        if (!(camera.focus_distance > 0.0f)) {
            throw InputError("camera: focus_distance must be positive");
        }
        m_aperture_radius = camera.aperture_radius;
        m_focus_distance = camera.focus_distance;
    }
}

radiosity::Ray Camera::generate_ray(float px, float py, const Vec2& u_lens) const {
    // Film coordinates, centred on the view axis, y up.
    const float sx = px * m_film_per_pixel_x - 0.5f * m_width * m_film_per_pixel_x;
    const float sy = 0.5f * m_height * m_film_per_pixel_y - py * m_film_per_pixel_y;
    radiosity::Ray ray;
    if (m_type == mesh::CameraType::orthographic) {
        ray.origin = m_position + sx * m_right + sy * m_up;
        ray.direction = m_forward;
        return ray;
    }
    // The pinhole direction, scaled so that its forward component is 1.
    const Vec3 through = m_forward + sx * m_right + sy * m_up;
    if (!needs_lens_sample()) {
        ray.origin = m_position;
        ray.direction = unit_vector(through);
        return ray;
    }
    // Thin lens: the ray from the lens point to where the pinhole ray meets the focal plane.
    const Vec2 disc = m_aperture_radius * sample_concentric_disk(u_lens);
    const Vec3 lens_offset = disc.x() * m_right + disc.y() * m_up;
    ray.origin = m_position + lens_offset;
    ray.direction = unit_vector(m_focus_distance * through - lens_offset);
    return ray;
}

}  // namespace radbake::whitted
