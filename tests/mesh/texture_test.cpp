// mesh/texture.cpp: mip levels keep the mean (power-of-two sizes exactly, other sizes to float
// rounding), wrap modes at the borders, the UV conventions (v = 0 at the bottom row, spheres
// latitude-longitude), triangle means against closed forms, and the aliasing of a checkerboard
// at grazing angles against a 64x supersampled reference, which falls from nearest to bilinear
// to trilinear to anisotropic.
#include "mesh/texture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace radbake::mesh {
namespace {

Image checkerboard(int size, int square) {
    Image image(size, size);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            image.at(x, y) = Rgb::Constant(((x / square + y / square) % 2) ? 0.9f : 0.1f);
        }
    }
    return image;
}

// Texel values k / 256: sums of four and their quarters are exact in float.
Image dyadic_noise(int w, int h, unsigned seed) {
    std::mt19937 rng(seed);
    Image image(w, h);
    for (Rgb& p : image.pixels) {
        for (int c = 0; c < 3; ++c) p[c] = static_cast<float>(rng() % 256) / 256.0f;
    }
    return image;
}

Eigen::Array3d mean_of(const Image& image) {
    Eigen::Array3d sum = Eigen::Array3d::Zero();
    for (const Rgb& p : image.pixels) sum += p.cast<double>();
    return sum / static_cast<double>(image.pixels.size());
}

TEST(Texture, PowerOfTwoLevelsKeepTheMeanExactly) {
    const Texture texture(dyadic_noise(16, 8, 1));
    ASSERT_EQ(texture.levels(), 5);  // 16x8, 8x4, 4x2, 2x1, 1x1
    EXPECT_EQ(texture.level(3).width, 2);
    EXPECT_EQ(texture.level(3).height, 1);
    const Eigen::Array3d base = mean_of(texture.level(0));
    for (int l = 1; l < texture.levels(); ++l) {
        const Eigen::Array3d m = mean_of(texture.level(l));
        for (int c = 0; c < 3; ++c) EXPECT_EQ(m[c], base[c]) << "level " << l;
    }
    // And each texel is its 2x2 block's box mean.
    const Image& l0 = texture.level(0);
    const Rgb box = 0.25f * (l0.at(2, 0) + l0.at(3, 0) + l0.at(2, 1) + l0.at(3, 1));
    EXPECT_EQ((texture.level(1).at(1, 0) - box).abs().maxCoeff(), 0.0f);
}

TEST(Texture, OddSizeLevelsAreAreaAveragesThatKeepTheMean) {
    const Texture texture(dyadic_noise(7, 5, 2));
    // 7x5 -> 3x2 -> 1x1: floor halving.
    ASSERT_EQ(texture.levels(), 3);
    EXPECT_EQ(texture.level(1).width, 3);
    EXPECT_EQ(texture.level(1).height, 2);
    const Eigen::Array3d base = mean_of(texture.level(0));
    for (int l = 1; l < texture.levels(); ++l) {
        const Eigen::Array3d m = mean_of(texture.level(l));
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c], base[c], 1e-6) << "level " << l;
    }
    // Destination texel 0 along x covers source texels [0, 7/3): 1, 1, 1/3 of a texel; along y
    // [0, 2.5): 1, 1, 1/2. Hand-computed weights (/ (7/3) / 2.5).
    const Image& s = texture.level(0);
    Eigen::Array3d expected = Eigen::Array3d::Zero();
    const double wx[3] = {1, 1, 1.0 / 3}, wy[3] = {1, 1, 0.5};
    for (int y = 0; y < 3; ++y) {
        for (int x = 0; x < 3; ++x) expected += wx[x] * wy[y] * s.at(x, y).cast<double>();
    }
    expected /= (7.0 / 3.0) * 2.5;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(texture.level(1).at(0, 0)[c], expected[c], 1e-6);
    EXPECT_NEAR(texture.level(2).at(0, 0)[0], base[0], 1e-6);
}

Image four_texels() {  // 2x2: top row a b, bottom row c d
    Image image(2, 2);
    image.at(0, 0) = Rgb(1, 0, 0);
    image.at(1, 0) = Rgb(0, 1, 0);
    image.at(0, 1) = Rgb(0, 0, 1);
    image.at(1, 1) = Rgb(1, 1, 1);
    return image;
}

TEST(Texture, VZeroIsTheBottomRow) {
    const Texture t(four_texels());
    EXPECT_TRUE((t.nearest(Vec2(0.25f, 0.25f), TextureWrap::clamp) == Rgb(0, 0, 1)).all());
    EXPECT_TRUE((t.nearest(Vec2(0.75f, 0.25f), TextureWrap::clamp) == Rgb(1, 1, 1)).all());
    EXPECT_TRUE((t.nearest(Vec2(0.25f, 0.75f), TextureWrap::clamp) == Rgb(1, 0, 0)).all());
    // Texel centres reproduce their texel under bilinear filtering.
    EXPECT_LT(
        (t.bilinear(Vec2(0.75f, 0.75f), 0, TextureWrap::repeat) - Rgb(0, 1, 0)).abs().maxCoeff(),
        1e-6f);
}

TEST(Texture, WrapModesAtTheBorders) {
    const Texture t(four_texels());
    // repeat: u = 1.25 is u = 0.25, u = -0.25 is u = 0.75.
    EXPECT_TRUE((t.nearest(Vec2(1.25f, 0.25f), TextureWrap::repeat) == Rgb(0, 0, 1)).all());
    EXPECT_TRUE((t.nearest(Vec2(-0.25f, 0.25f), TextureWrap::repeat) == Rgb(1, 1, 1)).all());
    // clamp: beyond the edge is the edge texel.
    EXPECT_TRUE((t.nearest(Vec2(-0.25f, 0.25f), TextureWrap::clamp) == Rgb(0, 0, 1)).all());
    EXPECT_TRUE((t.nearest(Vec2(3.0f, 2.0f), TextureWrap::clamp) == Rgb(0, 1, 0)).all());
    // Bilinear on the left border (u = 0, on the bottom row's centre line v = 0.25): repeat
    // mixes the right column in half and half, clamp keeps the left texel.
    const Rgb mixed = t.bilinear(Vec2(0.0f, 0.25f), 0, TextureWrap::repeat);
    EXPECT_LT((mixed - Rgb(0.5f, 0.5f, 1.0f)).abs().maxCoeff(), 1e-6f);
    const Rgb edge = t.bilinear(Vec2(0.0f, 0.25f), 0, TextureWrap::clamp);
    EXPECT_LT((edge - Rgb(0, 0, 1)).abs().maxCoeff(), 1e-6f);
}

TEST(Texture, SphereUvIsLatitudeLongitude) {
    auto near = [](const Vec2& a, const Vec2& b) { return (a - b).cwiseAbs().maxCoeff() < 1e-6f; };
    EXPECT_NEAR(sphere_uv(Vec3(0, 1, 0)).y(), 1.0f, 1e-6f);   // north pole: top row
    EXPECT_NEAR(sphere_uv(Vec3(0, -1, 0)).y(), 0.0f, 1e-6f);  // south pole: bottom row
    EXPECT_TRUE(near(sphere_uv(Vec3(0, 0, -1)), Vec2(0.5f, 0.5f)));
    EXPECT_TRUE(near(sphere_uv(Vec3(1, 0, 0)), Vec2(0.75f, 0.5f)));
    EXPECT_TRUE(near(sphere_uv(Vec3(-1, 0, 0)), Vec2(0.25f, 0.5f)));
    const float s = std::sqrt(0.5f);
    EXPECT_NEAR(sphere_uv(Vec3(0, s, -s)).y(), 0.75f, 1e-6f);  // 45 degrees north
}

TEST(Texture, TriangleMeanMatchesClosedForms) {
    // Constant: exact.
    Image flat(4, 4);
    for (Rgb& p : flat.pixels) p = Rgb(0.2f, 0.4f, 0.6f);
    const Texture constant(flat);
    const Rgb m =
        constant.triangle_mean({Vec2(0, 0), Vec2(3, 0.2f), Vec2(0.1f, 2)}, TextureWrap::repeat);
    EXPECT_LT((m - Rgb(0.2f, 0.4f, 0.6f)).abs().maxCoeff(), 1e-6f);
    // The two halves of the unit square of a checkerboard with repeat: each half's mean is the
    // texture mean 0.5 (the bilinear reconstruction is periodic and the halves are symmetric).
    const Texture checker(checkerboard(8, 2));
    const Rgb lower =
        checker.triangle_mean({Vec2(0, 0), Vec2(1, 0), Vec2(1, 1)}, TextureWrap::repeat, 4096);
    const Rgb upper =
        checker.triangle_mean({Vec2(0, 0), Vec2(1, 1), Vec2(0, 1)}, TextureWrap::repeat, 4096);
    EXPECT_NEAR(0.5f * (lower[0] + upper[0]), 0.5f, 1e-4f);
    // A triangle between the centres of texels x = 0, 1 and rows y = 6, 7 (u, v in
    // [1/16, 3/16]): all four lie in one check square, (0 / 2 + 6 / 2) odd, so 0.9 throughout.
    const Rgb square = checker.triangle_mean(
        {Vec2(0.0625f, 0.0625f), Vec2(0.1875f, 0.0625f), Vec2(0.0625f, 0.1875f)},
        TextureWrap::repeat, 4096);
    EXPECT_NEAR(square[0], 0.9f, 1e-5f);  // inside the square's inner texel centres: constant
}

// A checkerboard on the plane y = 0 seen by a pinhole camera at height 1 looking at a grazing
// angle: for every pixel its (u, v) and footprint come from the exact ray-plane intersection of
// the pixel centre and of its neighbours one pixel to the right and below; the reference is the
// mean of 8 x 8 bilinear samples over the pixel.
struct GrazingView {
    static constexpr int k_size = 48;
    Vec3 origin{0.0f, 1.0f, 0.0f};
    Vec3 forward = Vec3(0.0f, -0.12f, 1.0f).normalized();
    Vec3 right = Vec3(1, 0, 0);
    Vec3 up = right.cross(forward).normalized() * -1.0f;  // y up on the film
    float tan_half = std::tan(0.5f * 40.0f * k_pi / 180.0f);

    std::optional<Vec2> uv(float px, float py) const {
        const float sx = (2.0f * px / k_size - 1.0f) * tan_half;
        const float sy = (1.0f - 2.0f * py / k_size) * tan_half;
        const Vec3 d = forward + sx * right + sy * up;
        if (d.y() >= 0.0f) return std::nullopt;
        const float t = -origin.y() / d.y();
        const Vec3 p = origin + t * d;
        return Vec2(p.x() * 0.25f, p.z() * 0.25f);  // 4 scene units per texture repeat
    }
};

double aliasing_energy(const Texture& t, TextureFilter filter, const Image& reference) {
    const GrazingView view;
    double energy = 0;
    for (int y = 0; y < GrazingView::k_size; ++y) {
        for (int x = 0; x < GrazingView::k_size; ++x) {
            const float px = x + 0.5f, py = y + 0.5f;
            const auto c = view.uv(px, py), rx = view.uv(px + 1, py), ry = view.uv(px, py + 1);
            if (!c || !rx || !ry) continue;
            UvFootprint f{*c, *rx - *c, *ry - *c};
            const Rgb value = t.lookup(f, filter, TextureWrap::repeat);
            energy += (value - reference.at(x, y)).square().sum();
        }
    }
    return energy;
}

TEST(Texture, AliasingFallsFromNearestToAnisotropic) {
    const Texture t(checkerboard(256, 16));
    const GrazingView view;
    Image reference(GrazingView::k_size, GrazingView::k_size);
    constexpr int k_sub = 8;  // 64 samples per pixel
    for (int y = 0; y < GrazingView::k_size; ++y) {
        for (int x = 0; x < GrazingView::k_size; ++x) {
            Rgb sum = Rgb::Zero();
            for (int j = 0; j < k_sub; ++j) {
                for (int i = 0; i < k_sub; ++i) {
                    const auto uv = view.uv(x + (i + 0.5f) / k_sub, y + (j + 0.5f) / k_sub);
                    if (uv) sum += t.bilinear(*uv, 0, TextureWrap::repeat);
                }
            }
            reference.at(x, y) = sum / float(k_sub * k_sub);
        }
    }
    const double nearest = aliasing_energy(t, TextureFilter::nearest, reference);
    const double bilinear = aliasing_energy(t, TextureFilter::bilinear, reference);
    const double trilinear = aliasing_energy(t, TextureFilter::trilinear, reference);
    const double anisotropic = aliasing_energy(t, TextureFilter::anisotropic, reference);
    std::printf("aliasing energy: nearest %.3f, bilinear %.3f, trilinear %.3f, anisotropic %.3f\n",
                nearest, bilinear, trilinear, anisotropic);
    EXPECT_GT(nearest, bilinear);
    EXPECT_GT(bilinear, trilinear);
    EXPECT_GT(trilinear, anisotropic);
    // The filters must matter: the best has well under half the aliasing of the worst.
    EXPECT_LT(anisotropic, 0.5 * nearest);
}

TEST(Texture, FilterNamesRoundTrip) {
    for (TextureFilter f : {TextureFilter::nearest, TextureFilter::bilinear,
                            TextureFilter::trilinear, TextureFilter::anisotropic}) {
        EXPECT_EQ(parse_texture_filter(texture_filter_name(f)), f);
    }
    EXPECT_FALSE(parse_texture_filter("box"));
    EXPECT_EQ(parse_texture_wrap("clamp"), TextureWrap::clamp);
    EXPECT_FALSE(parse_texture_wrap("mirror"));
}

}  // namespace
}  // namespace radbake::mesh
