// The sky's direction <-> pixel mapping (Mitsuba 3's envmap convention, docs/sky.md) by hand,
// and the scene file's "sky" record with its errors.
#include "mesh/sky.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "mesh/input_files.h"
#include "mesh/sampling.h"
#include "mesh/scene_loader.h"

namespace radbake::mesh {
namespace {

using radbake_test::input_error;
using radbake_test::without_dir;
using radbake_test::write_file;

/// An 8 x 4 map whose pixel (x, y) holds (x, y, 1): the lookup says which pixel it used.
Sky labelled_sky(float rotate_y_degrees) {
    Sky sky;
    sky.kind = Sky::Kind::map;
    sky.map = Image(8, 4);
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 8; ++x) sky.map.at(x, y) = Rgb(float(x), float(y), 1.0f);
    }
    sky.rotate_y_degrees = rotate_y_degrees;
    return sky;
}

void expect_pixel(const Sky& sky, const Vec3& direction, int x, int y) {
    const Rgb l = sky.radiance_from(direction.normalized());
    EXPECT_EQ(l[0], float(x)) << direction.transpose();
    EXPECT_EQ(l[1], float(y)) << direction.transpose();
}

TEST(SkyMapping, DirectionsLandOnTheirPixels) {
    // u = atan2(x, -z) / 2 pi: -z is u = 0, +x a quarter turn, +z half, -x three quarters;
    // v = acos(y) / pi: the horizon is v = 1/2, the top row the zenith. Each direction is
    // worked out by hand well inside its pixel of the 8 x 4 map (45 x 45 degrees each).
    const Sky sky = labelled_sky(0);
    expect_pixel(sky, {0.2f, -0.1f, -1}, 0, 2);    // u = 11.3 / 360 = 0.031, v = 95.6 / 180
    expect_pixel(sky, {1, -0.1f, 0.2f}, 2, 2);     // u = 101.3 / 360 = 0.281
    expect_pixel(sky, {-0.2f, -0.1f, 1}, 4, 2);    // u = (360 - 168.7) / 360 = 0.531
    expect_pixel(sky, {-1, -0.1f, -0.2f}, 6, 2);   // u = (360 - 78.7) / 360 = 0.781
    expect_pixel(sky, {0.05f, 1, -0.1f}, 0, 0);    // v = 6.4 / 180
    expect_pixel(sky, {0.05f, -1, -0.1f}, 0, 3);   // v = 173.6 / 180
    expect_pixel(sky, {1, 0.5f, 0.2f}, 2, 1);      // v = 63.9 / 180 = 0.355
    expect_pixel(sky, {-0.01f, -0.3f, -1}, 7, 2);  // just west of -z: u = 0.998
    // Exact values: u = 1/8 at 45 degrees between -z and +x; v = 1/4 at 45 degrees up.
    const Vec2 uv = sky_uv_from_direction(Vec3(1, std::sqrt(2.0f), -1).normalized());
    EXPECT_NEAR(uv.x(), 0.125f, 1e-6f);
    EXPECT_NEAR(uv.y(), 0.25f, 1e-6f);
    const Vec3 d = sky_direction_from_uv(Vec2(0.125f, 0.25f));
    EXPECT_NEAR(d.x(), 0.5f, 1e-6f);
    EXPECT_NEAR(d.y(), std::sqrt(0.5f), 1e-6f);
    EXPECT_NEAR(d.z(), -0.5f, 1e-6f);
}

TEST(SkyMapping, RotateYTurnsTheMapAboutUp) {
    // R_y(90) takes local -z to world -x (and +z to +x): world (x, y, z) looks up local
    // (-z, y, x).
    const Sky sky = labelled_sky(90);
    expect_pixel(sky, {-1, -0.1f, -0.2f}, 0, 2);  // local (0.2, -0.1, -1)
    expect_pixel(sky, {0.2f, -0.1f, -1}, 2, 2);   // local (1, -0.1, 0.2)
    expect_pixel(sky, {1, -0.1f, 0.2f}, 4, 2);    // local (-0.2, -0.1, 1)
    expect_pixel(sky, {0.05f, 1, -0.1f}, 2, 0);   // local (0.1, 1, 0.05): u = 116.6 / 360
    // Half a turn: world (x, y, z) looks up local (-x, y, -z).
    expect_pixel(labelled_sky(180), {-0.2f, -0.1f, 1}, 0, 2);
}

TEST(SkyMapping, DirectionsAndTextureCoordinatesRoundTrip) {
    for (int i = 0; i < 64; ++i) {
        for (int j = 1; j < 32; ++j) {
            const Vec2 uv((i + 0.5f) / 64.0f, j / 32.0f);
            const Vec3 d = sky_direction_from_uv(uv);
            EXPECT_NEAR(d.norm(), 1.0f, 1e-6f);
            const Vec2 back = sky_uv_from_direction(d);
            EXPECT_NEAR(back.x(), uv.x(), 1e-5f);
            EXPECT_NEAR(back.y(), uv.y(), 1e-5f);
        }
    }
    const Sky sky = labelled_sky(37);
    for (int k = 0; k < 100; ++k) {
        const Vec3 w =
            sample_uniform_sphere(Vec2((k + 0.5f) / 100.0f, (k * 0.618034f) - int(k * 0.618034f)));
        const Vec3 back = sky.world_from_local(sky.local_from_world(w));
        EXPECT_LT((back - w).norm(), 1e-6f);
    }
}

TEST(SkyMapping, ConstantSkyAndScale) {
    Sky sky;
    EXPECT_TRUE((sky.radiance_from(Vec3(0, 1, 0)) == 0.0f).all());
    sky.kind = Sky::Kind::constant;
    sky.radiance = Rgb(1, 2, 3);
    sky.scale = 2;
    EXPECT_TRUE((sky.radiance_from(Vec3(0, 0, 1)) == Rgb(2, 4, 6)).all());
}

const char* k_objects = R"("materials": {"white": {"type": "diffuse", "reflectance": 0.5}},
    "objects": [{"mesh": "tri.obj", "material": "white"}])";

/// A scene file's text: k_objects and the given sky. Appended piece by piece: GCC 12 at -O1
/// warns (-Warray-bounds, a false positive) about the chain of string + string.
std::string scene_with_sky(const std::string& sky) {
    std::string text = "{";
    text += k_objects;
    text += ", \"sky\": ";
    text += sky;
    text += "}";
    return text;
}

std::string sky_error(const std::string& sky) {
    write_file("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    const auto path = write_file("bad.json", scene_with_sky(sky));
    return without_dir(input_error([&] { load_scene(path); }));
}

TEST(SkyLoader, ReadsConstantAndMapSkies) {
    write_file("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    const auto constant = write_file("constant.json", scene_with_sky(R"({"radiance": [1, 2, 3]})"));
    const Scene a = load_scene(constant);
    EXPECT_EQ(a.sky.kind, Sky::Kind::constant);
    EXPECT_TRUE((a.sky.radiance == Rgb(1, 2, 3)).all());
    EXPECT_TRUE(a.warnings.empty()) << "a sky lights the scene: no \"no emitter\" warning";
    write_exr(labelled_sky(0).map, radbake_test::scratch_dir() / "sky.exr");
    const auto mapped = write_file(
        "map.json", scene_with_sky(R"({"texture": "sky.exr", "rotate_y": 30, "scale": 0.5})"));
    const Scene b = load_scene(mapped);
    EXPECT_EQ(b.sky.kind, Sky::Kind::map);
    EXPECT_EQ(b.sky.map.width, 8);
    EXPECT_EQ(b.sky.rotate_y_degrees, 30.0f);
    EXPECT_EQ(b.sky.scale, 0.5f);
    EXPECT_NE(a.content_hash(), b.content_hash());
}

TEST(SkyLoader, BadSkiesNameTheKey) {
    EXPECT_EQ(sky_error(R"({"radiance": [1, -2, 3]})"),
              "bad.json: sky.radiance: radiance [1, -2, 3] is negative");
    EXPECT_EQ(sky_error(R"({"radiance": 1, "texture": "sky.exr"})"),
              "bad.json: sky: give exactly one of \"radiance\" or \"texture\"");
    EXPECT_EQ(sky_error(R"({})"), "bad.json: sky: give exactly one of \"radiance\" or \"texture\"");
    EXPECT_EQ(sky_error(R"({"radiance": 1, "colour": 2})").rfind("bad.json: sky", 0), 0u);
    EXPECT_EQ(sky_error(R"({"radiance": 1, "scale": -1})"),
              "bad.json: sky.scale: must be zero or more");
    EXPECT_EQ(sky_error(R"({"radiance": 1, "rotate_y": 10})"),
              "bad.json: sky.rotate_y: only a \"texture\" sky turns");
    EXPECT_EQ(sky_error(R"({"texture": "nothing.exr"})"),
              "bad.json: sky.texture: nothing.exr: no such file");
    EXPECT_EQ(sky_error(R"({"texture": "sky.png"})"),
              "bad.json: sky.texture: \"sky.png\" is not an OpenEXR file (.exr)");
    write_file("broken.exr", "not an exr");
    EXPECT_NE(sky_error(R"({"texture": "broken.exr"})").find("bad.json: sky.texture: broken.exr: "),
              std::string::npos);
    Image nan(2, 1);
    nan.at(1, 0) = Rgb(0, -1, 0);
    write_exr(nan, radbake_test::scratch_dir() / "negative.exr");
    EXPECT_EQ(sky_error(R"({"texture": "negative.exr"})"),
              "bad.json: sky.texture: negative.exr: pixel (1, 0) is [0, -1, 0], not a finite "
              "radiance >= 0");
}

}  // namespace
}  // namespace radbake::mesh
