#include "mesh/image.h"

#include <gtest/gtest.h>
#include <stb/stb_image.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "mesh/errors.h"
#include "mesh/random.h"
#include "scratch.h"

namespace radbake {
namespace {

std::filesystem::path tmp(const char* name) {
    const std::filesystem::path dir = radbake_test::scratch_dir();
    std::filesystem::create_directories(dir);
    return dir / name;
}

TEST(Image, ExrRoundTripIsExactInFloat32) {
    Image image(37, 19);
    Rng rng(1);
    for (Rgb& p : image.pixels) {
        // Values over a wide range, including HDR ones and exact zeros.
        p = Rgb(rng.uniform() * 1e4f, rng.uniform() * 1e-3f,
                rng.uniform() < 0.1f ? 0.0f : rng.uniform());
    }
    const auto path = tmp("round_trip.exr");
    write_exr(image, path);
    const Image back = read_exr(path);
    ASSERT_EQ(back.width, 37);
    ASSERT_EQ(back.height, 19);
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        ASSERT_EQ(back.pixels[i][0], image.pixels[i][0]) << i;
        ASSERT_EQ(back.pixels[i][1], image.pixels[i][1]) << i;
        ASSERT_EQ(back.pixels[i][2], image.pixels[i][2]) << i;
    }
    // Top row stays the top row.
    EXPECT_EQ(back.at(0, 0)[0], image.at(0, 0)[0]);
    EXPECT_EQ(back.at(36, 18)[2], image.at(36, 18)[2]);
}

TEST(Image, ReadingABadFileIsAnInputErrorNamingIt) {
    const auto missing = tmp("missing.exr");
    std::filesystem::remove(missing);
    try {
        read_exr(missing);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("missing.exr"), std::string::npos);
    }
    const auto junk = tmp("junk.exr");
    {
        std::FILE* f = std::fopen(junk.c_str(), "wb");
        std::fputs("not an exr file", f);
        std::fclose(f);
    }
    EXPECT_THROW(read_exr(junk), InputError);
}

TEST(Image, WritingIntoAMissingFolderFailsAndLeavesNothing) {
    Image image(2, 2);
    const auto path = tmp("no_such_folder") / "x.exr";
    EXPECT_THROW(write_exr(image, path), InputError);
    EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(Image, SrgbCurveExposureAndClamp) {
    Image image(4, 1);
    image.at(0, 0) = Rgb(0.0f, 1.0f, 0.5f);
    image.at(1, 0) = Rgb(0.002f, 0.2158605f, 100.0f);  // linear 0.2158605 is sRGB 128/255
    image.at(2, 0) = Rgb(-1.0f, std::nanf(""), 0.25f);
    image.at(3, 0) = Rgb(0.125f, 0.125f, 0.125f);
    const Picture p = to_srgb(image, 0.0f);
    EXPECT_EQ(p.rgb[0], 0);
    EXPECT_EQ(p.rgb[1], 255);
    EXPECT_EQ(p.rgb[2], 188);  // 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354
    EXPECT_EQ(p.rgb[3], 7);    // 12.92 * 0.002 * 255 = 6.6 (linear segment)
    EXPECT_EQ(p.rgb[4], 128);
    EXPECT_EQ(p.rgb[5], 255);  // clamped
    EXPECT_EQ(p.rgb[6], 0);    // negative clamps to black
    EXPECT_EQ(p.rgb[7], 0);    // NaN shows black
    // +3 EV: 0.125 * 8 = 1 -> white.
    const Picture bright = to_srgb(image, 3.0f);
    EXPECT_EQ(bright.rgb[9], 255);
    EXPECT_EQ(bright.rgb[8], 255);  // 0.25 * 8 clamps
}

TEST(Image, PngRoundTripThroughStb) {
    Picture p;
    p.width = 3;
    p.height = 2;
    p.rgb = {0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 250, 251, 252};
    const auto path = tmp("picture.png");
    write_png(p, path);
    int w = 0, h = 0, n = 0;
    unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 3);
    ASSERT_NE(data, nullptr);
    EXPECT_EQ(w, 3);
    EXPECT_EQ(h, 2);
    for (int i = 0; i < 18; ++i) EXPECT_EQ(data[i], p.rgb[static_cast<std::size_t>(i)]) << i;
    stbi_image_free(data);
}

TEST(Image, ReadPngGivesTheStoredValues) {
    Picture p;
    p.width = 2;
    p.height = 3;
    p.rgb = {0, 1, 2, 3, 4, 5, 128, 129, 130, 200, 201, 202, 253, 254, 255, 7, 77, 177};
    const auto path = tmp("read.png");
    write_png(p, path);
    const Picture back = read_png(path);
    EXPECT_EQ(back.width, 2);
    EXPECT_EQ(back.height, 3);
    EXPECT_EQ(back.rgb, p.rgb);
}

TEST(Image, ReadPngRefusesMissingAndForeignFiles) {
    EXPECT_THROW(read_png(tmp("missing.png")), InputError);
    const auto text = tmp("text.png");
    std::ofstream(text) << "plain text, not a picture\n";
    try {
        read_png(text);
        ADD_FAILURE() << "read a text file as PNG";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("text.png"), std::string::npos) << e.what();
    }
    // An EXR is an image too, but not a PNG.
    const auto exr = tmp("image.exr");
    write_exr(Image(2, 2), exr);
    EXPECT_THROW(read_png(exr), InputError);
}

}  // namespace
}  // namespace radbake
