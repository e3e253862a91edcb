#include "whitted/camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/whitted/scene_fixtures.h"
#include "whitted/scene_geometry.h"

namespace radbake::whitted {
namespace {

float angle_between(const Vec3& a, const Vec3& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0f, 1.0f));
}

TEST(Camera, CornellBoxRedWallIsOnTheLeft) {
    const mesh::Scene scene = test::cornell_box();
    const SceneGeometry g(scene);
    const PinholeCamera camera(scene.camera);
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
    const PinholeCamera camera(scene.camera);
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
    const PinholeCamera camera(c);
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
    const PinholeCamera tall(c);
    EXPECT_NEAR(angle_between(tall.generate_ray(50, 0).direction, Vec3(0, 0, 1)), half_y, 1e-5f);
    EXPECT_NEAR(angle_between(tall.generate_ray(0, 200).direction, Vec3(0, 0, 1)),
                std::atan(0.25f * std::tan(half_y)), 1e-5f);
    // Up in the image is +y in the world.
    EXPECT_GT(camera.generate_ray(200, 1).direction.y(), 0.0f);
}

}  // namespace
}  // namespace radbake::whitted
