// Tests whitted/whitted_renderer.cpp on hand-made bakes with known radiosity: what a camera ray
// reads on each side of a patch (flat and smooth), mirrors, glass in a uniform enclosure (the
// Fresnel weights must sum to 1), render-time direct light against the analytic point-to-square
// form factor, final gather in a closed box, determinism and the bake/scene check.
#include "whitted/whitted_renderer.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <functional>

#include "mesh/errors.h"
#include "whitted/camera.h"

namespace radbake::whitted {
namespace {

using mesh::Material;
using mesh::MaterialType;

std::uint32_t add_material(mesh::Scene& scene, MaterialType type, const Rgb& reflectance,
                           const Rgb& emission = Rgb::Zero()) {
    Material m;
    m.name = "m" + std::to_string(scene.materials.size());
    m.type = type;
    m.reflectance = reflectance;
    m.emission = emission;
    scene.materials.push_back(m);
    return static_cast<std::uint32_t>(scene.materials.size() - 1);
}

// Quad p0 p1 p2 p3 (counter-clockwise seen from the front) as two triangles.
void add_quad(mesh::Scene& scene, const std::array<Point3, 4>& p, std::uint32_t material) {
    mesh::TriangleMesh m;
    m.name = "quad";
    m.positions.assign(p.begin(), p.end());
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    m.face_material = {material, material};
    scene.meshes.push_back(m);
}

// Axis-aligned box [lo, hi] with faces pointing inward.
void add_inward_box(mesh::Scene& scene, const Point3& lo, const Point3& hi,
                    std::uint32_t material) {
    const Point3 c[8] = {{lo.x(), lo.y(), lo.z()}, {hi.x(), lo.y(), lo.z()},
                         {hi.x(), hi.y(), lo.z()}, {lo.x(), hi.y(), lo.z()},
                         {lo.x(), lo.y(), hi.z()}, {hi.x(), lo.y(), hi.z()},
                         {hi.x(), hi.y(), hi.z()}, {lo.x(), hi.y(), hi.z()}};
    // Outward-facing quads (counter-clockwise from outside), reversed to face inward.
    const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                             {3, 7, 6, 2}, {0, 4, 7, 3}, {1, 2, 6, 5}};
    for (const auto& f : faces) add_quad(scene, {c[f[3]], c[f[2]], c[f[1]], c[f[0]]}, material);
}

/// A bake whose patches are the scene's diffuse triangles, each corner its own shading vertex,
/// with radiosity (front, back) and indirect from the given functions of the patch.
using PatchValue = std::function<Rgb(const mesh::Patch&, int side)>;
radiosity::Bake make_bake(const mesh::Scene& scene, const PatchValue& radiosity,
                          const PatchValue& indirect) {
    radiosity::Bake bake;
    bake.scene_hash = scene.content_hash();
    for (std::size_t o = 0; o < scene.meshes.size(); ++o) {
        const mesh::TriangleMesh& m = scene.meshes[o];
        for (std::size_t t = 0; t < m.triangles.size(); ++t) {
            const Material& mat = scene.materials[m.face_material[t]];
            if (mat.type != MaterialType::diffuse) continue;
            mesh::Patch p;
            const auto base = static_cast<std::uint32_t>(bake.patches.positions.size());
            for (int k = 0; k < 3; ++k)
                bake.patches.positions.push_back(m.positions[m.triangles[t][k]]);
            p.vertices = {base, base + 1, base + 2};
            p.object = static_cast<std::uint32_t>(o);
            p.source_face = static_cast<std::uint32_t>(t);
            p.material = m.face_material[t];
            const Point3& a = bake.patches.positions[base];
            const Point3& b = bake.patches.positions[base + 1];
            const Point3& c = bake.patches.positions[base + 2];
            const Vec3 cross = (b - a).cross(c - a);
            p.area = 0.5f * cross.norm();
            p.normal = cross.normalized();
            p.centroid = (a + b + c) / 3.0f;
            p.reflectance = mat.reflectance;
            p.emittance = k_pi * mat.emission;
            bake.patches.patches.push_back(p);
        }
    }
    radiosity::VertexRadiance& vr = bake.vertices;
    for (std::size_t i = 0; i < bake.patches.patches.size(); ++i) {
        const mesh::Patch& p = bake.patches.patches[i];
        for (int side = 0; side < 2; ++side) {
            bake.radiosity.push_back(radiosity(p, side));
            bake.indirect.push_back(indirect(p, side));
        }
        const auto base = static_cast<std::uint32_t>(vr.positions.size());
        vr.corners.push_back({base, base + 1, base + 2});
        for (int k = 0; k < 3; ++k) {
            vr.positions.push_back(bake.patches.positions[p.vertices[k]]);
            vr.radiance_front.push_back(radiosity(p, 0) / k_pi);
            vr.radiance_back.push_back(radiosity(p, 1) / k_pi);
            vr.indirect_front.push_back(indirect(p, 0) / k_pi);
            vr.indirect_back.push_back(indirect(p, 1) / k_pi);
            vr.source_vertex.push_back(p.vertices[k]);
        }
    }
    return bake;
}

Rgb zero(const mesh::Patch&, int) { return Rgb::Zero(); }

mesh::Camera camera_at(const Point3& position, const Point3& look_at, float fov, int size) {
    mesh::Camera c;
    c.position = position;
    c.look_at = look_at;
    c.fov_y_degrees = fov;
    c.width = c.height = size;
    return c;
}

// A unit quad in z = 0 whose front faces -z; its two patches carry different radiosity.
mesh::Scene two_patch_scene() {
    mesh::Scene scene;
    const auto white = add_material(scene, MaterialType::diffuse, Rgb::Constant(0.5f));
    add_quad(scene, {Point3(-1, -1, 0), Point3(-1, 1, 0), Point3(1, 1, 0), Point3(1, -1, 0)},
             white);
    scene.camera = camera_at(Point3(0, 0, -3), Point3(0, 0, 0), 30, 16);
    return scene;
}

Rgb two_patch_value(const mesh::Patch& p, int side) {
    const float base = (p.source_face == 0 ? 1.0f : 4.0f) + (side == 1 ? 10.0f : 0.0f);
    return k_pi * Rgb(base, base + 1, base + 2);
}

TEST(WhittedRenderer, FlatShadingReadsEachSidesRadiosityOverPi) {
    for (int side = 0; side < 2; ++side) {
        mesh::Scene scene = two_patch_scene();
        if (side == 1) scene.camera = camera_at(Point3(0, 0, 3), Point3(0, 0, 0), 30, 16);
        const radiosity::Bake bake = make_bake(scene, two_patch_value, zero);
        WhittedOptions options;
        options.shading = BakeShading::flat;
        options.samples_per_pixel = 4;
        const Image image = render_whitted(scene, bake, options);
        const float lo = side == 0 ? 1.0f : 11.0f, hi = lo + 3.0f;
        int low = 0, high = 0;
        for (const Rgb& p : image.pixels) {
            // Every pixel is a mix a (lo, lo+1, lo+2) + (1-a) (hi, hi+1, hi+2).
            EXPECT_GE(p[0], lo - 1e-4f);
            EXPECT_LE(p[0], hi + 1e-4f);
            EXPECT_NEAR(p[1] - p[0], 1.0f, 1e-4f);
            EXPECT_NEAR(p[2] - p[0], 2.0f, 1e-4f);
            low += std::fabs(p[0] - lo) < 1e-4f;
            high += std::fabs(p[0] - hi) < 1e-4f;
        }
        EXPECT_GT(low, 50);
        EXPECT_GT(high, 50);
    }
}

TEST(WhittedRenderer, SmoothShadingInterpolatesVertexRadianceLinearly) {
    const mesh::Scene scene = two_patch_scene();
    radiosity::Bake bake = make_bake(scene, two_patch_value, zero);
    // Vertex radiance that is a linear function of position: interpolation reproduces it.
    auto linear = [](const Point3& x) { return Rgb(2 + x.x(), 2 + x.y(), 3 + x.x() - x.y()); };
    for (std::size_t v = 0; v < bake.vertices.positions.size(); ++v) {
        bake.vertices.radiance_front[v] = linear(bake.vertices.positions[v]);
    }
    WhittedOptions options;
    options.samples_per_pixel = 1;
    const Image image = render_whitted(scene, bake, options);
    const Camera camera(scene.camera);
    // One sample per pixel lands somewhere in the pixel: compare with the value at its corners'
    // range, i.e. within the radiance change across one pixel (about 0.05 here).
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 16; ++x) {
            const radiosity::Ray ray = camera.generate_ray(x + 0.5f, y + 0.5f);
            const float t = -ray.origin.z() / ray.direction.z();
            const Rgb expected = linear(ray.origin + t * ray.direction);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(image.at(x, y)[c], expected[c], 0.12f);
        }
    }
}

TEST(WhittedRenderer, MirrorShowsTheWallScaledByItsReflectance) {
    mesh::Scene scene;
    const auto white = add_material(scene, MaterialType::diffuse, Rgb::Constant(0.5f));
    const auto chrome = add_material(scene, MaterialType::mirror, Rgb(0.5f, 0.25f, 1.0f));
    // Mirror at z = 0 facing the camera (-z); a large diffuse wall behind the camera faces +z.
    add_quad(scene, {Point3(-2, -2, 0), Point3(-2, 2, 0), Point3(2, 2, 0), Point3(2, -2, 0)},
             chrome);
    add_quad(scene,
             {Point3(-20, -20, -6), Point3(20, -20, -6), Point3(20, 20, -6), Point3(-20, 20, -6)},
             white);
    scene.camera = camera_at(Point3(0, 0, -3), Point3(0, 0, 0), 30, 8);
    const radiosity::Bake bake = make_bake(
        scene,
        [](const mesh::Patch&, int side) {
            return side == 0 ? Rgb(k_pi * Rgb(1, 2, 3)) : Rgb(Rgb::Zero());
        },
        zero);
    for (BakeShading shading : {BakeShading::flat, BakeShading::smooth}) {
        WhittedOptions options;
        options.shading = shading;
        options.samples_per_pixel = 4;
        const Image image = render_whitted(scene, bake, options);
        for (const Rgb& p : image.pixels) {
            EXPECT_NEAR(p[0], 0.5f, 1e-4f);
            EXPECT_NEAR(p[1], 0.5f, 1e-4f);
            EXPECT_NEAR(p[2], 3.0f, 1e-4f);
        }
        // With no specular bounce allowed the mirror is black.
        options.max_depth = 0;
        EXPECT_EQ(render_whitted(scene, bake, options).at(4, 4)[2], 0.0f);
    }
}

TEST(WhittedRenderer, GlassInAUniformEnclosureConservesRadiance) {
    // Inside a closed box of uniform radiance, every branch of the glass ray tree ends on the
    // wall, so the pixel is the wall radiance times the sum of the Fresnel weights (R + T = 1)
    // less what the branch cut-off drops. The depth limit is lifted: near the silhouette a ray
    // reflects inside the ball many times at almost total reflection, and the default of 10
    // bounces drops up to 1% there.
    for (FresnelMode fresnel : {FresnelMode::exact, FresnelMode::schlick}) {
        mesh::Scene scene;
        const auto white = add_material(scene, MaterialType::diffuse, Rgb::Constant(0.5f));
        const auto glass = add_material(scene, MaterialType::dielectric, Rgb::Constant(1.0f));
        scene.materials[glass].ior = 1.5f;
        add_inward_box(scene, Point3(-5, -5, -5), Point3(5, 5, 5), white);
        scene.spheres.push_back({"glass ball", Point3(0, 0, 0), 1.0f, glass});
        scene.camera = camera_at(Point3(0, 0, -4), Point3(0, 0, 0), 30, 12);
        const radiosity::Bake bake = make_bake(
            scene, [](const mesh::Patch&, int) { return Rgb(Rgb::Constant(k_pi)); }, zero);
        WhittedOptions options;
        options.fresnel = fresnel;
        options.samples_per_pixel = 4;
        options.max_depth = 1000;
        const Image image = render_whitted(scene, bake, options);
        for (const Rgb& p : image.pixels) EXPECT_NEAR(p[0], 1.0f, 2e-3f);
    }
}

TEST(WhittedRenderer, FresnelModesDifferOnGlassOverACheckerboard) {
    // Same scene with a non-uniform wall: each face of the box has radiance 1 + its index, so
    // the face behind the camera (z = -5) has 1 and the one ahead (z = 5) has 2. Exact and
    // Schlick weights give different images, and the same value at the centre.
    mesh::Scene scene;
    const auto white = add_material(scene, MaterialType::diffuse, Rgb::Constant(0.5f));
    const auto glass = add_material(scene, MaterialType::dielectric, Rgb::Constant(1.0f));
    scene.materials[glass].ior = 1.5f;
    add_inward_box(scene, Point3(-5, -5, -5), Point3(5, 5, 5), white);
    scene.spheres.push_back({"glass ball", Point3(0, 0, 0), 1.0f, glass});
    scene.camera = camera_at(Point3(0, 0, -4), Point3(0, 0, 0), 30, 12);
    const radiosity::Bake bake = make_bake(
        scene, [](const mesh::Patch& p, int) { return Rgb(Rgb::Constant(k_pi * (1 + p.object))); },
        zero);
    WhittedOptions options;
    const Image exact = render_whitted(scene, bake, options);
    options.fresnel = FresnelMode::schlick;
    const Image schlick = render_whitted(scene, bake, options);
    double diff = 0;
    for (std::size_t i = 0; i < exact.pixels.size(); ++i)
        diff += std::fabs(exact.pixels[i][0] - schlick.pixels[i][0]);
    EXPECT_GT(diff, 1e-3);
    // Near the centre the rays meet both surfaces of the ball almost head on (within about 5
    // degrees), where both modes give R = ((n - 1) / (n + 1))^2 = 0.04: the ball reflects
    // 2R / (1 + R) of the face behind (the first reflection plus every internal bounce) and
    // transmits (1 - R) / (1 + R) of the face ahead.
    const double r = 0.04;
    const double expected = 2 * r / (1 + r) * 1.0 + (1 - r) / (1 + r) * 2.0;  // 1.9231
    for (const Image* image : {&exact, &schlick}) {
        for (const auto& [x, y] :
             {std::pair{5, 5}, std::pair{6, 5}, std::pair{5, 6}, std::pair{6, 6}}) {
            EXPECT_NEAR(image->at(x, y)[0], expected, 2e-3 * expected) << x << ", " << y;
        }
    }
}

// Form factor from a point to a parallel a x b rectangle at distance c, the point under one of
// its corners (Howell's catalogue, configuration B-3).
double corner_form_factor(double a, double b, double c) {
    const double x = a / c, y = b / c;
    const double sx = std::sqrt(1 + x * x), sy = std::sqrt(1 + y * y);
    return (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy)) / (2 * k_pi);
}

TEST(WhittedRenderer, DirectLightMatchesThePointToSquareFormFactor) {
    mesh::Scene scene;
    const Rgb le(3.0f, 2.0f, 1.0f);
    const auto floor = add_material(scene, MaterialType::diffuse, Rgb(0.8f, 0.5f, 0.25f));
    const auto lamp = add_material(scene, MaterialType::diffuse, Rgb::Constant(0.0f), le);
    add_quad(scene, {Point3(-5, 0, -5), Point3(-5, 0, 5), Point3(5, 0, 5), Point3(5, 0, -5)},
             floor);
    const float s = 0.25f, h = 1.0f;  // lamp: square of side 2s at height h, facing down
    add_quad(scene, {Point3(-s, h, -s), Point3(s, h, -s), Point3(s, h, s), Point3(-s, h, s)}, lamp);
    scene.camera = camera_at(Point3(0, 0.4f, -2), Point3(0, 0, 0), 2, 5);
    // The bake holds garbage direct light: direct+baked must not read it; indirect is zero.
    const radiosity::Bake bake = make_bake(
        scene, [](const mesh::Patch&, int) { return Rgb(Rgb::Constant(100.0f)); }, zero);
    WhittedOptions options;
    options.gi = GiMode::direct_baked;
    options.samples_per_pixel = 64;
    options.light_samples = 4;
    const Image image = render_whitted(scene, bake, options);
    const double f = 4 * corner_form_factor(s, s, h);
    for (int c = 0; c < 3; ++c) {
        const double expected = scene.materials[floor].reflectance[c] * le[c] * f;
        EXPECT_NEAR(image.at(2, 2)[c], expected, 0.01 * expected) << c;
    }
}

TEST(WhittedRenderer, GatherInAClosedBoxSeesRhoTimesTheWalls) {
    mesh::Scene scene;
    const auto white = add_material(scene, MaterialType::diffuse, Rgb(0.5f, 0.25f, 0.75f));
    add_inward_box(scene, Point3(-1, -1, -1), Point3(1, 1, 1), white);
    scene.camera = camera_at(Point3(0, 0.5f, -0.5f), Point3(0, -1, 0.2f), 30, 6);
    const Rgb wall(2.0f, 4.0f, 6.0f);  // radiance of every wall's inner side
    const radiosity::Bake bake = make_bake(
        scene,
        [&](const mesh::Patch&, int side) {
            return side == 0 ? Rgb(k_pi * wall) : Rgb(Rgb::Zero());
        },
        [](const mesh::Patch&, int side) {
            return side == 0 ? Rgb(k_pi * Rgb(1, 1, 1)) : Rgb(Rgb::Zero());
        });
    WhittedOptions options;
    options.samples_per_pixel = 4;
    options.gi = GiMode::gather;
    const Image gather = render_whitted(scene, bake, options);
    options.gi = GiMode::baked;
    const Image baked = render_whitted(scene, bake, options);
    options.gi = GiMode::direct_baked;
    const Image direct_baked = render_whitted(scene, bake, options);
    for (std::size_t i = 0; i < gather.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(gather.pixels[i][c], scene.materials[white].reflectance[c] * wall[c],
                        1e-4f);
            EXPECT_NEAR(baked.pixels[i][c], wall[c], 1e-4f);
            EXPECT_NEAR(direct_baked.pixels[i][c], 1.0f, 1e-5f);  // no lights: indirect only
        }
    }
}

// A lit white box with a glass sphere, a bake of made-up values, a camera looking down at it.
struct GlassBox {
    mesh::Scene scene;
    radiosity::Bake bake;
};
GlassBox glass_box() {
    GlassBox box;
    mesh::Scene& scene = box.scene;
    const auto white = add_material(scene, MaterialType::diffuse, Rgb::Constant(0.5f));
    const auto lamp =
        add_material(scene, MaterialType::diffuse, Rgb::Constant(0.5f), Rgb::Constant(5));
    const auto glass = add_material(scene, MaterialType::dielectric, Rgb::Constant(1.0f));
    add_inward_box(scene, Point3(-2, -2, -2), Point3(2, 2, 2), white);
    add_quad(scene,
             {Point3(-0.5f, 1.9f, -0.5f), Point3(0.5f, 1.9f, -0.5f), Point3(0.5f, 1.9f, 0.5f),
              Point3(-0.5f, 1.9f, 0.5f)},
             lamp);
    scene.spheres.push_back({"glass", Point3(0, -1, 0), 0.7f, glass});
    scene.camera = camera_at(Point3(0, 0, -1.9f), Point3(0, -0.5f, 0), 60, 40);
    box.bake = make_bake(
        scene, [](const mesh::Patch& p, int) { return Rgb(Rgb::Constant(1.0f + p.source_face)); },
        [](const mesh::Patch& p, int) { return Rgb(Rgb::Constant(0.5f + p.object)); });
    return box;
}

bool same_bytes(const Image& a, const Image& b) {
    return a.pixels.size() == b.pixels.size() &&
           std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Rgb)) == 0;
}

TEST(WhittedRenderer, SameBytesForOneAndTwoThreads) {
    const GlassBox box = glass_box();
    const mesh::Scene& scene = box.scene;
    const radiosity::Bake& bake = box.bake;
    for (GiMode gi : {GiMode::baked, GiMode::direct_baked, GiMode::gather}) {
        WhittedOptions options;
        options.gi = gi;
        options.samples_per_pixel = 3;
        Image one, two;
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
            one = render_whitted(scene, bake, options);
        }
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
            two = render_whitted(scene, bake, options);
        }
        ASSERT_EQ(one.pixels.size(), two.pixels.size());
        for (std::size_t i = 0; i < one.pixels.size(); ++i) {
            ASSERT_EQ(0, std::memcmp(one.pixels[i].data(), two.pixels[i].data(), sizeof(Rgb)));
        }
    }
}

TEST(WhittedRenderer, EveryPixelFilterAndCameraGivesTheSameBytesForOneAndTwoThreads) {
    GlassBox box = glass_box();
    for (const mesh::CameraType type :
         {mesh::CameraType::pinhole, mesh::CameraType::thin_lens, mesh::CameraType::orthographic}) {
        box.scene.camera.type = type;
        box.scene.camera.aperture_radius = 0.2f;
        box.scene.camera.focus_distance = 2.0f;
        box.scene.camera.view_height = 3.0f;
        for (PixelFilterKind filter : {PixelFilterKind::box, PixelFilterKind::tent,
                                       PixelFilterKind::gaussian, PixelFilterKind::mitchell}) {
            WhittedOptions options;
            options.gi = GiMode::direct_baked;
            options.samples_per_pixel = 2;
            options.pixel_filter = filter;
            Image one, two;
            {
                tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
                one = render_whitted(box.scene, box.bake, options);
            }
            {
                tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
                two = render_whitted(box.scene, box.bake, options);
            }
            EXPECT_TRUE(same_bytes(one, two))
                << "camera " << int(type) << ", filter " << int(filter);
        }
    }
}

// Largest per-channel difference between two images of one size.
float max_difference(const Image& a, const Image& b) {
    float d = 0.0f;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        d = std::max(d, (a.pixels[i] - b.pixels[i]).abs().maxCoeff());
    }
    return d;
}

TEST(WhittedRenderer, ThinLensFocusedOnTheBakeShowsItSharp) {
    // The two patches of the quad (z = 0, 3 units away) meet along a diagonal edge. Focused on
    // the quad's plane, every lens ray of a film point lands where the pinhole ray does, so the
    // image is the pinhole's; focused elsewhere, the edge blurs.
    mesh::Scene scene = two_patch_scene();
    const radiosity::Bake bake = make_bake(scene, two_patch_value, zero);
    WhittedOptions options;
    options.samples_per_pixel = 16;
    const Image pinhole = render_whitted(scene, bake, options);
    scene.camera.type = mesh::CameraType::thin_lens;
    scene.camera.aperture_radius = 0.3f;
    scene.camera.focus_distance = 3.0f;
    const Image focused = render_whitted(scene, bake, options);
    EXPECT_LT(max_difference(pinhole, focused), 1e-3f);
    scene.camera.focus_distance = 1.5f;
    const Image blurred = render_whitted(scene, bake, options);
    EXPECT_GT(max_difference(pinhole, blurred), 0.5f);
}

TEST(WhittedRenderer, OrthographicImageDoesNotChangeWithDistance) {
    mesh::Scene scene = two_patch_scene();
    const radiosity::Bake bake = make_bake(scene, two_patch_value, zero);
    scene.camera.type = mesh::CameraType::orthographic;
    scene.camera.view_height = 1.5f;  // inside the quad [-1, 1]^2
    WhittedOptions options;
    options.samples_per_pixel = 4;
    const Image near = render_whitted(scene, bake, options);
    scene.camera.position = Point3(0, 0, -300);
    const Image far = render_whitted(scene, bake, options);
    EXPECT_LT(max_difference(near, far), 1e-3f);
    // Both show the two patches: about half the pixels each.
    int first = 0;
    for (const Rgb& p : near.pixels) first += std::fabs(p[0] - 1.0f) < 1e-4f;
    EXPECT_NEAR(first, 128, 20);
}

TEST(WhittedRenderer, BakeOfAnotherSceneIsRejected) {
    mesh::Scene scene = two_patch_scene();
    const radiosity::Bake bake = make_bake(scene, two_patch_value, zero);
    EXPECT_NO_THROW(check_bake_matches(scene, bake, "out/bake"));
    mesh::Scene moved = scene;
    moved.meshes[0].positions[0].x() += 0.5f;
    try {
        check_bake_matches(moved, bake, "out/bake");
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("bake out/bake was made for another scene"),
                  std::string::npos);
    }
    radiosity::Bake short_bake = bake;
    short_bake.radiosity.pop_back();
    EXPECT_THROW(WhittedRenderer(scene, short_bake), InputError);
    WhittedOptions bad;
    bad.samples_per_pixel = 0;
    EXPECT_THROW(render_whitted(scene, bake, bad), InputError);
}

}  // namespace
}  // namespace radbake::whitted
