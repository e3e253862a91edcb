#include "whitted/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mesh/errors.h"
#include "sanitized.h"
#include "tests/whitted/scene_fixtures.h"
#include "whitted/path_tracer.h"
#include "whitted/scene_geometry.h"

namespace radbake::whitted {
namespace {

// A camera at the origin looking along +z (right = -x, up = +y), fov_y 30 degrees, 64 x 48.
mesh::Camera camera_record(mesh::CameraType type) {
    mesh::Camera c;
    c.type = type;
    c.position = Point3(0, 0, 0);
    c.look_at = Point3(0, 0, 1);
    c.fov_y_degrees = 30.0f;
    c.width = 64;
    c.height = 48;
    return c;
}

// Where a ray meets the plane at depth `depth` along the camera's forward axis, in the camera's
// (right, up) coordinates.
Vec2 lateral_at_depth(const Camera& camera, const radiosity::Ray& ray, float depth) {
    const Vec3 o = ray.origin - camera.position();
    const float t = (depth - o.dot(camera.forward())) / ray.direction.dot(camera.forward());
    const Vec3 x = o + t * ray.direction;
    return Vec2(x.dot(camera.right()), x.dot(camera.up()));
}

// The film point whose ray for lens sample u passes through q, with the camera as a black box:
// for a fixed lens point the lateral position at q's depth is affine in the film point, so three
// rays determine it. The result is checked by tracing the ray through it.
Vec2 film_point_through(const Camera& camera, const Point3& q, const Vec2& u) {
    const float depth = (q - camera.position()).dot(camera.forward());
    const Vec2 target((q - camera.position()).dot(camera.right()),
                      (q - camera.position()).dot(camera.up()));
    const Vec2 at0 = lateral_at_depth(camera, camera.generate_ray(0, 0, u), depth);
    const Vec2 at_x = lateral_at_depth(camera, camera.generate_ray(1, 0, u), depth);
    const Vec2 at_y = lateral_at_depth(camera, camera.generate_ray(0, 1, u), depth);
    Eigen::Matrix2f m;
    m.col(0) = at_x - at0;
    m.col(1) = at_y - at0;
    const Vec2 p = m.inverse() * (target - at0);
    const Vec2 check = lateral_at_depth(camera, camera.generate_ray(p.x(), p.y(), u), depth);
    EXPECT_LT((check - target).norm(), 1e-4f * depth) << "not affine at " << u.transpose();
    return p;
}

// Lens samples on a grid over [0, 1)^2, and the ones on its boundary (which the concentric map
// sends to the rim of the lens).
std::vector<Vec2> lens_grid(int n) {
    std::vector<Vec2> u;
    for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) u.emplace_back(float(i) / n, float(j) / n);
    }
    return u;
}
bool on_rim(const Vec2& u) {
    return u.x() == 0.0f || u.x() == 1.0f || u.y() == 0.0f || u.y() == 1.0f;
}

float angle_between(const Vec3& a, const Vec3& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0f, 1.0f));
}

TEST(Camera, CornellBoxRedWallIsOnTheLeft) {
    const mesh::Scene scene = test::cornell_box();
    const SceneGeometry g(scene);
    const Camera camera(scene.camera);
    const auto left = g.intersect(camera.generate_ray(20.5f, 128.5f));
    const auto right = g.intersect(camera.generate_ray(235.5f, 128.5f));
    ASSERT_TRUE(left.has_value());
    ASSERT_TRUE(right.has_value());
    EXPECT_EQ(left->material, test::k_red);
    EXPECT_GT(left->position.x(), 540.0f);
    EXPECT_EQ(right->material, test::k_green);
    EXPECT_LT(right->position.x(), 10.0f);
    // Rows grow downward: the ceiling (y = 548.8) near the top, the floor near the bottom.
    const auto top = g.intersect(camera.generate_ray(128.5f, 20.5f));
    const auto bottom = g.intersect(camera.generate_ray(100.5f, 235.5f));
    ASSERT_TRUE(top && bottom);
    EXPECT_NEAR(top->position.y(), 548.8f, 0.01f);
    EXPECT_NEAR(bottom->position.y(), 0.0f, 0.01f);
}

TEST(Camera, PixelCentreRaysHitWhereTheGeometrySays) {
    // Project back-wall points (z = 559.2) with the camera's own basis and check that the ray
    // through the projected image point hits the same point.
    const mesh::Scene scene = test::cornell_box(255, 255);
    const SceneGeometry g(scene);
    const Camera camera(scene.camera);
    // The centre pixel's centre of an odd-sized image looks straight along the axis.
    EXPECT_NEAR((camera.generate_ray(127.5f, 127.5f).direction - Vec3(0, 0, 1)).norm(), 0.0f,
                1e-6f);
    const float tan_half = std::tan(0.5f * 39.3077f * k_pi / 180.0f);
    for (const Point3& target :
         {Point3(400, 400, 559.2f), Point3(150, 320, 559.2f), Point3(530, 100, 559.2f)}) {
        // Camera basis of design.md: forward +z, right = forward x up = -x, up = +y.
        const Vec3 d = target - scene.camera.position;
        const float sx = -d.x() / d.z(), sy = d.y() / d.z();
        const float px = (sx / tan_half + 1.0f) * 0.5f * 255.0f;
        const float py = (1.0f - sy / tan_half) * 0.5f * 255.0f;
        const auto hit = g.intersect(camera.generate_ray(px, py));
        ASSERT_TRUE(hit.has_value());
        EXPECT_NEAR((hit->position - target).norm(), 0.0f, 0.05f) << target.transpose();
    }
    // A pixel-centre ray through the middle of the lamp finds the lamp.
    const Vec3 d = Point3(278, 548.7f, 279.5f) - scene.camera.position;
    const float px = (-d.x() / d.z() / tan_half + 1.0f) * 0.5f * 255.0f;
    const float py = (1.0f - d.y() / d.z() / tan_half) * 0.5f * 255.0f;
    const auto lamp =
        g.intersect(camera.generate_ray(std::floor(px) + 0.5f, std::floor(py) + 0.5f));
    ASSERT_TRUE(lamp.has_value());
    EXPECT_EQ(lamp->material, test::k_lamp);
}

TEST(Camera, NonSquareImagesKeepFovYVertical) {
    mesh::Camera c;
    c.position = Point3(0, 0, 0);
    c.look_at = Point3(0, 0, 1);
    c.fov_y_degrees = 60.0f;
    c.width = 400;
    c.height = 100;
    const Camera camera(c);
    const float half_y = 30.0f * k_pi / 180.0f;
    // Top and bottom edge centres are fov_y / 2 from the axis whatever the aspect ratio.
    EXPECT_NEAR(angle_between(camera.generate_ray(200, 0).direction, Vec3(0, 0, 1)), half_y, 1e-5f);
    EXPECT_NEAR(angle_between(camera.generate_ray(200, 100).direction, Vec3(0, 0, 1)), half_y,
                1e-5f);
    // The horizontal half-angle follows from the aspect ratio: tan = 4 tan(30 degrees).
    EXPECT_NEAR(angle_between(camera.generate_ray(0, 50).direction, Vec3(0, 0, 1)),
                std::atan(4.0f * std::tan(half_y)), 1e-5f);
    c.width = 100;
    c.height = 400;
    const Camera tall(c);
    EXPECT_NEAR(angle_between(tall.generate_ray(50, 0).direction, Vec3(0, 0, 1)), half_y, 1e-5f);
    EXPECT_NEAR(angle_between(tall.generate_ray(0, 200).direction, Vec3(0, 0, 1)),
                std::atan(0.25f * std::tan(half_y)), 1e-5f);
    // Up in the image is +y in the world.
    EXPECT_GT(camera.generate_ray(200, 1).direction.y(), 0.0f);
}

TEST(Camera, ThinLensWithoutApertureIsThePinhole) {
    mesh::Camera c = camera_record(mesh::CameraType::thin_lens);
    c.focus_distance = 7.0f;
    const Camera lens(c), pinhole(camera_record(mesh::CameraType::pinhole));
    EXPECT_FALSE(lens.needs_lens_sample());
    for (float px : {0.0f, 13.25f, 64.0f}) {
        const radiosity::Ray a = lens.generate_ray(px, 20.5f, Vec2(0.9f, 0.1f));
        const radiosity::Ray b = pinhole.generate_ray(px, 20.5f);
        EXPECT_EQ(a.origin, b.origin);
        EXPECT_EQ(a.direction, b.direction);
    }
}

TEST(Camera, ThinLensKeepsAPointOnTheFocalPlaneSharp) {
    mesh::Camera c = camera_record(mesh::CameraType::thin_lens);
    c.aperture_radius = 0.5f;
    c.focus_distance = 10.0f;
    const Camera lens(c), pinhole(camera_record(mesh::CameraType::pinhole));
    ASSERT_TRUE(lens.needs_lens_sample());
    // The focal plane is the plane z = 10 (not the sphere of radius 10): an off-axis point on
    // it projects to one film point for every lens point, the pinhole's.
    const Point3 q(-2.0f, 1.5f, 10.0f);
    const Vec2 p0 = film_point_through(pinhole, q, Vec2(0.5f, 0.5f));
    for (const Vec2& u : lens_grid(8)) {
        EXPECT_LT((film_point_through(lens, q, u) - p0).norm(), 1e-3f) << u.transpose();
    }
    // The other way round: all rays of one film point meet on the focal plane, where the
    // pinhole ray does, and they leave from points of the lens disc.
    const radiosity::Ray chief = pinhole.generate_ray(40.25f, 7.75f);
    const Vec2 meet = lateral_at_depth(pinhole, chief, 10.0f);
    float widest = 0.0f;
    for (const Vec2& u : lens_grid(8)) {
        const radiosity::Ray ray = lens.generate_ray(40.25f, 7.75f, u);
        EXPECT_NEAR(ray.direction.norm(), 1.0f, 1e-6f);
        EXPECT_NEAR(ray.origin.z(), 0.0f, 1e-7f);  // on the lens plane through the position
        EXPECT_LE(ray.origin.norm(), 0.5f + 1e-6f);
        widest = std::max(widest, ray.origin.norm());
        EXPECT_LT((lateral_at_depth(lens, ray, 10.0f) - meet).norm(), 1e-5f) << u.transpose();
    }
    EXPECT_NEAR(widest, 0.5f, 1e-6f);
}

TEST(Camera, ThinLensCircleOfConfusionHasThePredictedRadius) {
    // A point at depth d seen through a lens of radius A focused at depth f: the rays from the
    // lens rim through the point meet the focal plane on a circle of radius A |d - f| / d
    // (similar triangles about the point), and a pixel spans f 2 tan(fov_y / 2) / H on the focal
    // plane, so on the film the circle of confusion has radius, in pixels,
    //     c = A |d - f| / d * H / (2 f tan(fov_y / 2)).
    const float a = 0.4f, f = 10.0f;
    mesh::Camera c = camera_record(mesh::CameraType::thin_lens);
    c.aperture_radius = a;
    c.focus_distance = f;
    const Camera lens(c), pinhole(camera_record(mesh::CameraType::pinhole));
    const float tan_half = std::tan(0.5f * 30.0f * k_pi / 180.0f);
    for (const float d : {4.0f, 7.0f, 25.0f, 200.0f}) {
        const Point3 q(0.3f * d * tan_half, -0.2f * d * tan_half, d);  // off axis
        const float predicted = a * std::fabs(d - f) / d * 48.0f / (2.0f * f * tan_half);
        const Vec2 p0 = film_point_through(pinhole, q, Vec2(0.5f, 0.5f));
        Vec2 mean = Vec2::Zero();
        int count = 0;
        for (const Vec2& u : lens_grid(16)) {
            const float r = (film_point_through(lens, q, u) - p0).norm();
            if (on_rim(u)) {
                EXPECT_NEAR(r, predicted, 1e-3f * predicted + 1e-4f) << "d " << d;
            } else {
                EXPECT_LT(r, predicted * (1.0f + 1e-3f)) << "d " << d;
            }
            mean += film_point_through(lens, q, u);
            ++count;
        }
        // The blur circle is centred on the pinhole image.
        EXPECT_LT((mean / count - p0).norm(), 1e-3f * predicted) << "d " << d;
    }
}

// An emitting sphere of radius `radius` at (0, 0, depth), alone in the dark.
mesh::Scene lone_emitter(const mesh::Camera& camera, float depth, float radius) {
    mesh::Scene scene;
    mesh::Material lamp;
    lamp.name = "lamp";
    lamp.reflectance = Rgb::Constant(0.5f);
    lamp.emission = Rgb::Constant(1.0f);
    scene.materials.push_back(lamp);
    scene.spheres.push_back({"lamp", Point3(0, 0, depth), radius, 0});
    scene.camera = camera;
    return scene;
}

// Second moment of the image about the image centre, sum L r^2 / sum L, in square pixels.
double second_moment(const Image& image) {
    double sum = 0, moment = 0;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const double l = image.at(x, y)[0];
            const double dx = x + 0.5 - 0.5 * image.width, dy = y + 0.5 - 0.5 * image.height;
            sum += l;
            moment += l * (dx * dx + dy * dy);
        }
    }
    return moment / sum;
}

TEST(Camera, PathTracedBlurOfAnOutOfFocusSphereHasThePredictedRadius) {
    RADBAKE_SKIP_WHEN_SANITIZED();
    // The image of a small emitting sphere is its sharp disc (radius s pixels) convolved with the
    // circle of confusion (radius c) and box-filtered by the pixels, so its second moment about
    // the centre is s^2 / 2 + c^2 / 2 + 1/6 (moments of independent offsets add; a uniform disc
    // of radius R has R^2 / 2, a unit box 1/12 per axis). Depth of field scales c only.
    mesh::Camera c = camera_record(mesh::CameraType::thin_lens);
    c.width = c.height = 64;
    c.fov_y_degrees = 10.0f;
    c.focus_distance = 10.0f;
    const float depth = 40.0f, radius = 0.4f;
    const float pixels_per_tan = 64.0f / (2.0f * std::tan(5.0f * k_pi / 180.0f));
    const float s = radius / std::sqrt(depth * depth - radius * radius) * pixels_per_tan;
    RenderOptions options;
    options.samples_per_pixel = 256;
    options.max_depth = 0;
    for (const float a : {0.0f, 0.15f, 0.3f}) {
        c.aperture_radius = a;
        const Image image = path_trace(lone_emitter(c, depth, radius), options);
        // c^2 from the moment, compared as squares so that the sharp case (c = 0) is fair.
        const double measured = 2.0 * (second_moment(image) - 1.0 / 6.0) - double(s) * s;
        const double predicted =
            a * std::fabs(depth - c.focus_distance) / depth * pixels_per_tan / c.focus_distance;
        EXPECT_NEAR(measured, predicted * predicted, 0.03 * predicted * predicted + 0.2)
            << "aperture " << a << ": c = " << std::sqrt(std::max(0.0, measured))
            << " pixels, predicted " << predicted;
    }
}

TEST(Camera, OrthographicRaysAreParallelFromTheFilmPlane) {
    mesh::Camera c = camera_record(mesh::CameraType::orthographic);
    c.position = Point3(1, 2, 3);
    c.look_at = Point3(1, 2, 4);
    c.view_height = 6.0f;
    const Camera camera(c);
    EXPECT_FALSE(camera.needs_lens_sample());
    for (float py : {0.0f, 11.5f, 48.0f}) {
        for (float px : {0.0f, 30.25f, 64.0f}) {
            const radiosity::Ray ray = camera.generate_ray(px, py);
            EXPECT_EQ(ray.direction, Vec3(0, 0, 1));
            EXPECT_NEAR((ray.origin - c.position).dot(camera.forward()), 0.0f, 1e-6f);
        }
    }
    // The film is view_height tall and view_height * 64 / 48 wide, centred on the position;
    // right is forward x up = -x, so the image's left edge is at +x.
    const Point3 top_left = camera.generate_ray(0, 0).origin;
    const Point3 bottom_right = camera.generate_ray(64, 48).origin;
    EXPECT_NEAR(top_left.y() - bottom_right.y(), 6.0f, 1e-5f);
    EXPECT_NEAR(top_left.x() - bottom_right.x(), 8.0f, 1e-5f);
    EXPECT_NEAR((camera.generate_ray(32, 24).origin - c.position).norm(), 0.0f, 1e-6f);
}

// Pixel-centre rays of `camera` that hit the scene.
int pixels_covered(const mesh::Scene& scene) {
    const SceneGeometry g(scene);
    const Camera camera(scene.camera);
    int covered = 0;
    for (int y = 0; y < camera.height(); ++y) {
        for (int x = 0; x < camera.width(); ++x) {
            covered += g.intersect(camera.generate_ray(x + 0.5f, y + 0.5f)).has_value();
        }
    }
    return covered;
}

TEST(Camera, OrthographicImageSizeDoesNotDependOnDistance) {
    mesh::Camera c = camera_record(mesh::CameraType::orthographic);
    c.width = c.height = 64;
    c.view_height = 4.0f;  // 16 pixels per unit
    const int near = pixels_covered(lone_emitter(c, 3.0f, 1.0f));
    const int far = pixels_covered(lone_emitter(c, 300.0f, 1.0f));
    EXPECT_EQ(near, far);
    // A disc of radius 16 pixels: pi 16^2 = 804 pixel centres, give or take its rim.
    EXPECT_NEAR(near, k_pi * 256.0f, 0.02f * k_pi * 256.0f);
    // The same sphere through a pinhole shrinks with distance: the test can tell.
    mesh::Camera p = camera_record(mesh::CameraType::pinhole);
    p.width = p.height = 64;
    EXPECT_LT(pixels_covered(lone_emitter(p, 12.0f, 1.0f)),
              pixels_covered(lone_emitter(p, 6.0f, 1.0f)) / 3);
}

TEST(Camera, BadRecordsAreInputErrors) {
    mesh::Camera c = camera_record(mesh::CameraType::orthographic);
    c.view_height = 0.0f;
    EXPECT_THROW(Camera{c}, InputError);
    c = camera_record(mesh::CameraType::thin_lens);
    c.aperture_radius = -1.0f;
    EXPECT_THROW(Camera{c}, InputError);
    c.aperture_radius = 1.0f;
    c.focus_distance = 0.0f;
    EXPECT_THROW(Camera{c}, InputError);
    // fov_y means nothing to the orthographic camera.
    c = camera_record(mesh::CameraType::orthographic);
    c.fov_y_degrees = 0.0f;
    EXPECT_NO_THROW(Camera{c});
}

}  // namespace
}  // namespace radbake::whitted
