#pragma once
// The camera of both renderers (the path tracer and the Whitted renderer): pinhole, thin lens and
// orthographic, with the conventions of Mitsuba 3's perspective, thinlens and orthographic
// sensors in the frame of docs/design.md.
#include "mesh/scene.h"
#include "radiosity/ray_scene.h"

namespace radbake::whitted {

/// Primary rays for a mesh::Camera record. The film point (px, py) is in pixel units: pixel
/// (i, j) covers [i, i+1) x [j, j+1), its centre is (i + 0.5, j + 0.5), x grows right and y down.
/// - pinhole: rays from position through the film point, fov_y the vertical field of view.
/// - thin lens: origins uniform on the lens disc of radius aperture_radius about position (the
///   concentric map of the lens sample), spanned by right and up; every ray of one film point
///   meets the pinhole ray of that point on the focal plane, the plane at focus_distance along
///   forward (a plane, not a sphere, as in Mitsuba 3).
/// - orthographic: rays parallel to forward from the film plane through position, which is
///   view_height tall and view_height * width / height wide.
/// Rays start at their origin (no near clip) and have unit direction.
class Camera {
public:
    /// Throws InputError on a record load_scene would have refused (zero view direction, up
    /// parallel to it, fov_y outside (0, 180), empty image, negative or zero lengths).
    explicit Camera(const mesh::Camera& camera);

    /// True when generate_ray reads its lens sample (a thin lens with an aperture): renderers
    /// draw that sample only then, so pinhole and orthographic renders keep their sample
    /// streams.
    bool needs_lens_sample() const { return m_aperture_radius > 0.0f; }

    /// Primary ray through film point (px, py); u_lens in [0, 1)^2 picks the lens point (ignored
    /// unless needs_lens_sample(); the default is the lens centre).
    radiosity::Ray generate_ray(float px, float py, const Vec2& u_lens = Vec2(0.5f, 0.5f)) const;

    mesh::CameraType type() const { return m_type; }
    int width() const { return m_width; }
    int height() const { return m_height; }
    const Point3& position() const { return m_position; }
    const Vec3& forward() const { return m_forward; }
    const Vec3& right() const { return m_right; }
    const Vec3& up() const { return m_up; }

private:
    mesh::CameraType m_type;
    Point3 m_position;
    Vec3 m_forward, m_right, m_up;
    /// Film coordinate per pixel along x and y: for perspective cameras, screen units of
    /// tan(angle) (2 aspect tan(fov_y / 2) / width and 2 tan(fov_y / 2) / height); for the
    /// orthographic camera, world units (view_height / height both).
    float m_film_per_pixel_x = 0.0f, m_film_per_pixel_y = 0.0f;
    float m_aperture_radius = 0.0f;  ///< thin lens only; 0 otherwise
    float m_focus_distance = 1.0f;
    int m_width, m_height;
};

}  // namespace radbake::whitted
