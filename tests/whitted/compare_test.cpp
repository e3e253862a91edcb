// Tests whitted/compare.cpp: metrics against hand-computed values, the heatmap and the sheet,
// and `radbake compare`'s exit codes.
#include "whitted/compare.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "scratch.h"

namespace radbake::whitted {
namespace {

Image constant_image(int w, int h, const Rgb& value) {
    Image image(w, h);
    for (Rgb& p : image.pixels) p = value;
    return image;
}

// A smooth, non-constant test pattern.
Image pattern_image(int w, int h) {
    Image image(w, h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const float fx = static_cast<float>(x) / w, fy = static_cast<float>(y) / h;
            image.at(x, y) = Rgb(0.2f + 0.7f * fx, 0.1f + 0.5f * fy * fy, 0.05f + 0.3f * fx * fy);
        }
    }
    return image;
}

double srgb(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055; }

TEST(Compare, IdenticalImagesHaveZeroErrorAndSsimOne) {
    const Image a = pattern_image(40, 30);
    const ImageMetrics m = compare_images(a, a);
    EXPECT_EQ(m.rmse, 0.0);
    EXPECT_EQ(m.relmse, 0.0);
    EXPECT_EQ(m.mae, 0.0);
    EXPECT_NEAR(m.ssim, 1.0, 1e-12);
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(m.mean_relative_difference[c], 0.0);
        EXPECT_EQ(m.test_mean[c], m.reference_mean[c]);
    }
}

TEST(Compare, ConstantOffsetGivesKnownNumbers) {
    const Rgb y(0.5f, 0.25f, 1.0f);
    const float d = 0.125f;  // exact in binary, so the sums below are exact
    const Image reference = constant_image(16, 12, y);
    const Image test = constant_image(16, 12, y + d);
    const ImageMetrics m = compare_images(test, reference);
    EXPECT_NEAR(m.rmse, d, 1e-9);
    EXPECT_NEAR(m.mae, d, 1e-9);
    double relmse = 0;
    for (int c = 0; c < 3; ++c) relmse += d * d / (y[c] * y[c] + 0.01) / 3.0;
    EXPECT_NEAR(m.relmse, relmse, 1e-9);
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(m.test_mean[c], y[c] + d, 1e-7);
        EXPECT_NEAR(m.reference_mean[c], y[c], 1e-7);
        EXPECT_NEAR(m.mean_relative_difference[c], d / y[c], 1e-6);
    }
    // Constant images: the variance terms vanish and SSIM is its luminance term alone.
    const double la = srgb(std::min(1.0, static_cast<double>(luminance(y + d))));
    const double lb = srgb(static_cast<double>(luminance(y)));
    const double c1 = 1e-4;
    EXPECT_NEAR(m.ssim, (2 * la * lb + c1) / (la * la + lb * lb + c1), 1e-9);
    EXPECT_LT(m.ssim, 1.0);
}

TEST(Compare, SingleChangedPixelGivesKnownNumbers) {
    const int w = 20, h = 10;
    const Image reference = pattern_image(w, h);
    Image test = reference;
    const float y = reference.at(7, 3)[1];
    const float d = 0.75f;
    test.at(7, 3)[1] += d;
    const double n = 3.0 * w * h;
    const double dd = static_cast<double>(test.at(7, 3)[1]) - y;  // float rounding of y + d
    const ImageMetrics m = compare_images(test, reference);
    EXPECT_NEAR(m.rmse, std::sqrt(dd * dd / n), 1e-9);
    EXPECT_NEAR(m.mae, dd / n, 1e-9);
    EXPECT_NEAR(m.relmse, dd * dd / (static_cast<double>(y) * y + 0.01) / n, 1e-9);
    EXPECT_NEAR(m.test_mean[1] - m.reference_mean[1], dd / (w * h), 1e-7);
    EXPECT_EQ(m.test_mean[0], m.reference_mean[0]);
    EXPECT_LT(m.ssim, 1.0);
    EXPECT_GT(m.ssim, 0.5);

    const Image error = relative_error_map(test, reference);
    EXPECT_NEAR(error.at(7, 3)[0], dd / (y + 0.01) / 3.0, 1e-6);
    EXPECT_EQ(error.at(0, 0)[0], 0.0f);
}

TEST(Compare, SsimFallsAsNoiseGrows) {
    const Image reference = pattern_image(64, 64);
    double previous = 1.0;
    for (float amplitude : {0.02f, 0.1f, 0.4f}) {
        Image test = reference;
        for (int y = 0; y < 64; ++y) {
            for (int x = 0; x < 64; ++x) {
                // A deterministic checkerboard of +-amplitude: structure the reference lacks.
                test.at(x, y) += ((x + y) % 2 ? amplitude : -amplitude) * reference.at(x, y);
            }
        }
        const double s = compare_images(test, reference).ssim;
        EXPECT_LT(s, previous);
        previous = s;
    }
}

TEST(Compare, SizeMismatchThrowsInputError) {
    EXPECT_THROW(compare_images(Image(4, 4), Image(4, 5)), InputError);
    EXPECT_THROW(compare_images(Image(0, 0), Image(0, 0)), InputError);
}

TEST(Compare, HeatmapShowsTheErrorAndHasAColourBar) {
    const Image reference = constant_image(64, 48, Rgb::Constant(1.0f));
    Image test = reference;
    for (int y = 10; y < 20; ++y) {
        for (int x = 30; x < 40; ++x) test.at(x, y) = Rgb::Constant(1.5f);
    }
    CompareOptions options;
    EXPECT_NEAR(heatmap_scale(test, reference, options), 0.5, 1e-9);  // 0.5/1.01 rounds up to 0.5
    const Picture heat = make_heatmap(test, reference, options);
    ASSERT_GT(heat.width, 64);
    ASSERT_EQ(heat.height, 48);
    auto pixel = [&](int x, int y) {
        const std::size_t i = 3 * (static_cast<std::size_t>(y) * heat.width + x);
        return std::array<int, 3>{heat.rgb[i], heat.rgb[i + 1], heat.rgb[i + 2]};
    };
    // Zero error and full-scale error differ; the bar runs from the top colour to the bottom one.
    EXPECT_NE(pixel(0, 0), pixel(35, 15));
    const int bar_x = 64 + 6;
    // Bar rows sample the map at their centres: the ends are within a row of 0 and of full scale.
    const auto bottom = pixel(bar_x, 47), cold = pixel(0, 0);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(bottom[c], cold[c], 6);
    // 0.5/1.01 of a 0.5 scale is 99% of the bar: close to its top colour.
    const auto top = pixel(bar_x, 0), hot = pixel(35, 15);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(top[c], hot[c], 6);
    // Label text (black) drawn right of the bar.
    bool ink = false;
    for (int y = 0; y < heat.height; ++y) {
        for (int x = bar_x + 10; x < heat.width; ++x)
            ink = ink || pixel(x, y) == std::array{0, 0, 0};
    }
    EXPECT_TRUE(ink);
}

TEST(Compare, SheetHoldsBothImagesAndTheHeatmap) {
    const Image reference = pattern_image(50, 40);
    const Image test = constant_image(50, 40, Rgb::Constant(0.3f));
    const ImageMetrics m = compare_images(test, reference);
    const Picture sheet = make_sheet(test, reference, m);
    const Picture heat = make_heatmap(test, reference);
    EXPECT_GE(sheet.width, 50 + 50 + heat.width);
    EXPECT_GT(sheet.height, 40);
    EXPECT_EQ(sheet.rgb.size(), 3u * sheet.width * sheet.height);
}

TEST(Compare, JsonHasTheMetrics) {
    const Image a = pattern_image(8, 8);
    const std::string json = metrics_json(compare_images(a, a));
    for (const char* key : {"\"relmse\"", "\"rmse\"", "\"mae\"", "\"ssim\"", "\"test_mean\""}) {
        EXPECT_NE(json.find(key), std::string::npos) << key;
    }
}

TEST(Compare, NaNPixelsAreSafeInTheHeatmapAndTheSheet) {
    // A NaN clamped by std::clamp stays NaN; cast to an int it indexed the colour map out of
    // bounds (issue 13). A NaN pixel now shows as the largest error: the colour of a pixel whose
    // finite error is far beyond the scale.
    const Image reference = constant_image(8, 8, Rgb::Constant(0.5f));
    Image test = reference;
    test.at(2, 3) = Rgb(0.5f, NAN, 0.5f);
    test.at(5, 1) = Rgb::Constant(1e6f);
    test.at(6, 6) = Rgb::Constant(INFINITY);
    CompareOptions options;
    options.heatmap_max = 0.5;
    const Picture heat = make_heatmap(test, reference, options);
    auto colour = [&](int x, int y) {
        const std::size_t i = 3 * (static_cast<std::size_t>(y) * heat.width + x);
        return std::array<int, 3>{heat.rgb[i], heat.rgb[i + 1], heat.rgb[i + 2]};
    };
    EXPECT_EQ(colour(2, 3), colour(5, 1));
    EXPECT_EQ(colour(6, 6), colour(5, 1));
    EXPECT_NE(colour(0, 0), colour(5, 1));  // zero error is the bottom colour
    // Automatic scale over NaN and infinite errors, and the sheet with NaN metrics.
    const Picture automatic = make_heatmap(test, reference);
    EXPECT_EQ(automatic.height, 8);
    const ImageMetrics m = compare_images(test, reference);
    EXPECT_TRUE(std::isnan(m.rmse));
    const Picture sheet = make_sheet(test, reference, m);
    EXPECT_EQ(sheet.rgb.size(), 3u * sheet.width * sheet.height);
    // The tone-mapped NaN pixel is black, as to_srgb makes it.
    const Picture srgb_picture = to_srgb(test, 0);
    EXPECT_EQ(srgb_picture.rgb[3 * (3 * 8 + 2) + 1], 0);
}

TEST(Compare, CheckFiniteNamesTheFileAndTheFirstBadPixel) {
    Image image = constant_image(4, 3, Rgb::Constant(0.5f));
    EXPECT_NO_THROW(check_finite(image, "a.exr"));
    image.at(3, 1)[2] = -INFINITY;
    image.at(1, 2)[0] = NAN;
    try {
        check_finite(image, "a.exr");
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_STREQ(e.what(),
                     "a.exr: pixel (3, 1) is infinite (images must hold finite radiance)");
    }
}

int run(const std::string& arguments) {
    const std::string command = std::string(RADBAKE_BINARY) + " " + arguments + " > /dev/null 2>&1";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(CompareCommand, ExitCodes) {
    const std::filesystem::path dir = radbake_test::scratch_dir() / "compare_command";
    std::filesystem::create_directories(dir);
    const Image reference = pattern_image(32, 32);
    Image test = reference;
    test.at(3, 3) += 0.5f;
    write_exr(reference, dir / "ref.exr");
    write_exr(test, dir / "test.exr");
    write_exr(Image(32, 31), dir / "small.exr");
    const std::string ref = (dir / "ref.exr").string(), tst = (dir / "test.exr").string();
    EXPECT_EQ(run("compare " + ref + " " + ref + " --max-relmse 0"), 0);
    EXPECT_EQ(run("compare " + tst + " " + ref + " --max-relmse 1e-9"), 1);
    EXPECT_EQ(run("compare " + tst + " " + ref + " --max-relmse 0.1"), 0);
    EXPECT_EQ(run("compare " + tst + " " + (dir / "small.exr").string()), 2);
    EXPECT_EQ(run("compare " + tst + " " + (dir / "missing.exr").string()), 2);
    std::filesystem::remove(dir / "sheet.png");
    EXPECT_EQ(run("compare --json " + tst + " " + ref + " --sheet " + (dir / "sheet.png").string() +
                  " --heatmap " + (dir / "heat.png").string()),
              0);
    EXPECT_TRUE(std::filesystem::exists(dir / "sheet.png"));
    EXPECT_TRUE(std::filesystem::exists(dir / "heat.png"));
}

}  // namespace
}  // namespace radbake::whitted
