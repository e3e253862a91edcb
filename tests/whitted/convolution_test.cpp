// whitted/convolution: each kernel on small hand-computed images, kernel sums, borders, bad
// input, and every kernel and border against the naive reference in convolution_reference.h.
#include "whitted/convolution.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "tests/whitted/convolution_reference.h"

namespace radbake::whitted {
namespace {

/// A w x h image whose three channels all hold `values` (row-major, top row first).
Image grey_image(int w, int h, const std::vector<float>& values) {
    Image image(w, h);
    for (std::size_t p = 0; p < values.size(); ++p) image.pixels[p] = Rgb::Constant(values[p]);
    return image;
}

/// The 3 x 3 image 1..9, row by row.
Image nine() { return grey_image(3, 3, {1, 2, 3, 4, 5, 6, 7, 8, 9}); }

float value(const Image& image, int x, int y) { return image.at(x, y)[0]; }

Image filtered(const Image& image, const std::string& spec, Border border = Border::clamp) {
    return filter_image(image, parse_filter(spec), border);
}

TEST(Convolution, SobelOnHandComputedImage) {
    // Centre of 1..9: x: (1 - 3) + 2 (4 - 6) + (7 - 9) = -8; y: (1 + 4 + 3) - (7 + 16 + 9) = -24.
    EXPECT_EQ(value(filtered(nine(), "sobel-x"), 1, 1), -8.0f);
    EXPECT_EQ(value(filtered(nine(), "sobel-y"), 1, 1), -24.0f);
    EXPECT_FLOAT_EQ(value(filtered(nine(), "sobel"), 1, 1), std::sqrt(640.0f));
    // sobel-y is positive where the rows above are brighter (row 0 is the top row).
    const Image bright_top = grey_image(3, 3, {1, 1, 1, 0, 0, 0, 0, 0, 0});
    EXPECT_EQ(value(filtered(bright_top, "sobel-y"), 1, 1), 4.0f);
    EXPECT_EQ(value(filtered(bright_top, "sobel-x"), 1, 1), 0.0f);
    const Image bright_left = grey_image(3, 3, {1, 0, 0, 1, 0, 0, 1, 0, 0});
    EXPECT_EQ(value(filtered(bright_left, "sobel-x"), 1, 1), 4.0f);
}

TEST(Convolution, BordersAtTheCorner) {
    // Pixel (0, 0) of 1..9. clamp: rows [1 1 2; 1 1 2; 4 4 5]; zero: [0 0 0; 0 1 2; 0 4 5];
    // wrap: [9 7 8; 3 1 2; 6 4 5].
    EXPECT_EQ(value(filtered(nine(), "sobel-x", Border::clamp), 0, 0), -4.0f);
    EXPECT_EQ(value(filtered(nine(), "sobel-y", Border::clamp), 0, 0), -12.0f);
    EXPECT_EQ(value(filtered(nine(), "sobel-x", Border::zero), 0, 0), -9.0f);
    EXPECT_EQ(value(filtered(nine(), "sobel-y", Border::zero), 0, 0), -13.0f);
    EXPECT_EQ(value(filtered(nine(), "sobel-x", Border::wrap), 0, 0), 4.0f);
    EXPECT_EQ(value(filtered(nine(), "sobel-y", Border::wrap), 0, 0), 12.0f);
    // box:3 at (2, 2): clamp [5 6 6; 8 9 9; 8 9 9] / 9 = 69 / 9; zero (5 + 6 + 8 + 9) / 9.
    EXPECT_FLOAT_EQ(value(filtered(nine(), "box:3", Border::clamp), 2, 2), 69.0f / 9);
    EXPECT_FLOAT_EQ(value(filtered(nine(), "box:3", Border::zero), 2, 2), 28.0f / 9);
    // wrap: every 3 x 3 window of a 3 x 3 image holds each pixel once.
    EXPECT_FLOAT_EQ(value(filtered(nine(), "box:3", Border::wrap), 2, 2), 5.0f);
}

TEST(Convolution, SharpenAndGaussianOnAnImpulse) {
    std::vector<float> impulse(25, 0.0f);
    impulse[12] = 1.0f;  // centre of 5 x 5
    const Image i = grey_image(5, 5, impulse);
    const Image s = filtered(i, "sharpen");
    EXPECT_EQ(value(s, 2, 2), 5.0f);
    EXPECT_EQ(value(s, 1, 2), -1.0f);
    EXPECT_EQ(value(s, 2, 1), -1.0f);
    EXPECT_EQ(value(s, 1, 1), 0.0f);
    const Image g = filtered(i, "gaussian");
    EXPECT_EQ(value(g, 2, 2), 4.0f / 16);
    EXPECT_EQ(value(g, 1, 2), 2.0f / 16);
    EXPECT_EQ(value(g, 1, 1), 1.0f / 16);
    EXPECT_EQ(value(g, 0, 0), 0.0f);
    // Sharpen on 1..9 at the centre: 5 * 5 - (2 + 4 + 6 + 8) = 5.
    EXPECT_EQ(value(filtered(nine(), "sharpen"), 1, 1), 5.0f);
}

TEST(Convolution, CorrelationIsNotFlipped) {
    // The kernel that weighs the right-hand neighbour: the result at x is the pixel at x + 1.
    const Filter right = kernel_filter(parse_kernel_matrix("0,0,0;0,0,1;0,0,0"), "matrix");
    const Image ramp = grey_image(4, 1, {0, 10, 20, 30});
    const Image out = filter_image(ramp, right, Border::clamp);
    EXPECT_EQ(value(out, 0, 0), 10.0f);
    EXPECT_EQ(value(out, 2, 0), 30.0f);
    EXPECT_EQ(value(out, 3, 0), 30.0f);  // clamp
    EXPECT_EQ(value(filter_image(ramp, right, Border::wrap), 3, 0), 0.0f);
    // Top-left weight: the result at y is the pixel above (y - 1).
    const Filter above = kernel_filter(parse_kernel_matrix("1,0,0;0,0,0;0,0,0"), "matrix");
    const Image column = grey_image(2, 3, {1, 2, 3, 4, 5, 6});
    EXPECT_EQ(value(filter_image(column, above, Border::zero), 1, 2), 3.0f);
    EXPECT_EQ(value(filter_image(column, above, Border::zero), 1, 0), 0.0f);
}

TEST(Convolution, ChannelsAreFilteredSeparately) {
    Image image(3, 3);
    for (int p = 0; p < 9; ++p) image.pixels[p] = Rgb(p + 1.0f, 10.0f * (p + 1), -(p + 1.0f));
    const Image out = filtered(image, "sobel-x");
    EXPECT_EQ(out.at(1, 1)[0], -8.0f);
    EXPECT_EQ(out.at(1, 1)[1], -80.0f);
    EXPECT_EQ(out.at(1, 1)[2], 8.0f);
}

TEST(Convolution, GaussianTaps) {
    // sigma 1: radius 3, taps proportional to exp(-i^2 / 2).
    const std::vector<double> taps = gaussian_taps(1.0);
    ASSERT_EQ(taps.size(), 7u);
    const double total = 1 + 2 * (std::exp(-0.5) + std::exp(-2.0) + std::exp(-4.5));
    EXPECT_NEAR(taps[3], 1 / total, 1e-15);
    EXPECT_NEAR(taps[4], std::exp(-0.5) / total, 1e-15);
    EXPECT_NEAR(taps[6], std::exp(-4.5) / total, 1e-15);
    EXPECT_EQ(gaussian_taps(0.5).size(), 5u);  // radius ceil(1.5) = 2
    EXPECT_EQ(gaussian_taps(0.3).size(), 3u);  // radius ceil(0.9) = 1
}

TEST(Convolution, KernelSums) {
    EXPECT_EQ(sharpen_kernel().sum(), 1.0);
    EXPECT_EQ(gaussian3_kernel().sum(), 1.0);
    EXPECT_EQ(sobel_x_kernel().sum(), 0.0);
    EXPECT_EQ(sobel_y_kernel().sum(), 0.0);
    EXPECT_EQ(parse_filter("sobel").sum(), 0.0);
    for (const char* spec : {"gaussian:0.4", "gaussian:1", "gaussian:2.5", "box:1", "box:5"}) {
        EXPECT_NEAR(parse_filter(spec).sum(), 1.0, 1e-12) << spec;
    }
    // The course notes' sharpening matrix sums to 2 and is not symmetric.
    const Kernel notes = parse_kernel_matrix("0,-1,0;-1,4,1;0,-1,0");
    EXPECT_EQ(notes.sum(), 2.0);
    EXPECT_NE(notes.weight(0, 1), notes.weight(2, 1));
    // Brightness: a kernel summing to 1 keeps a constant image, one summing to 0 blackens it.
    const Image flat = grey_image(4, 4, std::vector<float>(16, 0.25f));
    for (const char* spec : {"sharpen", "gaussian", "gaussian:1.5", "box:3"}) {
        for (Border b : {Border::clamp, Border::wrap}) {
            const Image out = filtered(flat, spec, b);
            for (const Rgb& p : out.pixels) EXPECT_NEAR(p[0], 0.25f, 1e-7) << spec;
        }
    }
    for (const Rgb& p : filtered(flat, "sobel").pixels) EXPECT_EQ(p[0], 0.0f);
    const Image notes_out = filter_image(flat, kernel_filter(notes, "notes"), Border::clamp);
    EXPECT_EQ(value(notes_out, 1, 1), 0.5f);  // the notes' matrix doubles the brightness
}

TEST(Convolution, Normalize) {
    const Filter notes = kernel_filter(parse_kernel_matrix("0,-1,0;-1,4,1;0,-1,0"), "matrix");
    EXPECT_EQ(normalized(notes).sum(), 1.0);
    EXPECT_EQ(normalized(notes).kernel.weight(1, 1), 2.0);
    const Filter wide = normalized(kernel_filter(parse_kernel_matrix("1,1,1;1,1,1;1,1,1"), "m"));
    EXPECT_DOUBLE_EQ(wide.kernel.weight(0, 0), 1.0 / 9);
    EXPECT_THROW(normalized(parse_filter("sobel-x")), InputError);
    EXPECT_THROW(normalized(parse_filter("sobel")), InputError);
    EXPECT_NEAR(normalized(parse_filter("gaussian:1.2")).sum(), 1.0, 1e-12);
}

TEST(Convolution, EightBitValuesRoundAndClamp) {
    Picture picture;
    picture.width = 3;
    picture.height = 3;
    picture.rgb.assign(27, 0);
    for (int c = 0; c < 3; ++c) picture.rgb[3 * 4 + c] = 8;  // centre 8
    const Picture g = filter_picture(picture, parse_filter("gaussian"), Border::zero);
    EXPECT_EQ(g.rgb[3 * 4], 2);  // 32 / 16
    EXPECT_EQ(g.rgb[3 * 1], 1);  // 16 / 16
    EXPECT_EQ(g.rgb[3 * 0], 1);  // 8 / 16 = 0.5, rounded half away from zero
    picture.rgb.assign(27, 0);
    for (int c = 0; c < 3; ++c) picture.rgb[3 * 4 + c] = 200;
    const Picture s = filter_picture(picture, parse_filter("sharpen"), Border::zero);
    EXPECT_EQ(s.rgb[3 * 4], 255);  // 1000 clamped
    EXPECT_EQ(s.rgb[3 * 1], 0);    // -200 clamped
}

TEST(Convolution, BadInput) {
    for (const char* spec : {"", "laplace", "sobel-z", "gaussian:", "gaussian:0", "gaussian:-1",
                             "gaussian:abc", "gaussian:1e9", "gaussian:nan", "box:", "box:2",
                             "box:0", "box:3.5", "box:1003", "box:x"}) {
        EXPECT_THROW(parse_filter(spec), InputError) << spec;
    }
    for (const char* matrix : {"", "1,2;3,4", "1,2,3;4,5;6,7,8", "1,2,3", "1,x,3;4,5,6;7,8,9",
                               "1,2,3;4,5,6;7,8,inf", "1,,3;4,5,6;7,8,9"}) {
        EXPECT_THROW(parse_kernel_matrix(matrix), InputError) << matrix;
    }
    EXPECT_EQ(parse_kernel_matrix("2").size, 1);
    EXPECT_EQ(parse_kernel_matrix(" 1, 2 ,3;4,5,6;7,8,9").weight(1, 0), 2.0);
    EXPECT_THROW(parse_border("mirror"), InputError);
    try {
        parse_filter("laplace");
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("laplace"), std::string::npos);
    }
}

/// Every kernel the command offers, and matrices (the notes' one, a 5 x 5 with decimals).
struct Case {
    std::string name;
    std::string matrix;  ///< non-empty: --matrix
    bool normalize = false;
};

std::vector<Case> all_cases() {
    std::vector<Case> cases;
    for (const char* k : {"sobel-x", "sobel-y", "sobel", "sharpen", "gaussian", "gaussian:0.6",
                          "gaussian:1.3", "box:1", "box:3", "box:5"}) {
        cases.push_back({k, "", false});
    }
    cases.push_back({"matrix", "0,-1,0;-1,4,1;0,-1,0", false});
    cases.push_back({"matrix", "0,-1,0;-1,4,1;0,-1,0", true});
    cases.push_back({"matrix",
                     "0.1,0.2,0,0,-0.3;1,2,3,4,5;0.5,0.25,-1,0,0;0,0,0,0,1;-0.7,0,0.3,0,0.05",
                     false});
    return cases;
}

radbake_test::ReferenceKernel reference_matrix(const Kernel& k) { return {k.size, k.weights}; }

Filter library_filter(const Case& c) {
    Filter f = c.matrix.empty() ? parse_filter(c.name)
                                : kernel_filter(parse_kernel_matrix(c.matrix), "matrix");
    return c.normalize ? normalized(f) : f;
}

std::vector<double> reference(const std::vector<double>& plane, int w, int h, const Case& c,
                              const std::string& border) {
    const radbake_test::ReferenceKernel m = c.matrix.empty()
                                                ? radbake_test::ReferenceKernel{}
                                                : reference_matrix(parse_kernel_matrix(c.matrix));
    return radbake_test::reference_filter(plane, w, h, c.name, border, m, c.normalize);
}

const std::pair<Border, std::string> k_borders[] = {
    {Border::clamp, "clamp"}, {Border::zero, "zero"}, {Border::wrap, "wrap"}};

TEST(Convolution, MatchesTheReferenceOnFloatImages) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 4.0f);
    // 9 x 6, and 4 x 3: smaller than the 9 x 9 window of gaussian:1.3 (wrap wraps several times).
    for (const auto& [w, h] : {std::pair{9, 6}, std::pair{4, 3}, std::pair{1, 1}}) {
        Image image(w, h);
        for (Rgb& p : image.pixels) p = Rgb(u(rng), u(rng), u(rng));
        for (const Case& c : all_cases()) {
            for (const auto& [border, border_name] : k_borders) {
                const Image out = filter_image(image, library_filter(c), border);
                for (int ch = 0; ch < 3; ++ch) {
                    const auto ref =
                        reference(radbake_test::channel(image, ch), w, h, c, border_name);
                    for (std::size_t p = 0; p < ref.size(); ++p) {
                        ASSERT_NEAR(out.pixels[p][ch], ref[p],
                                    1e-6 * std::max(1.0, std::abs(ref[p])))
                            << c.name << " " << c.matrix << " " << border_name << " " << w << "x"
                            << h << " pixel " << p;
                    }
                }
            }
        }
    }
}

TEST(Convolution, MatchesTheReferenceBitForBitOnEightBitPictures) {
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> u(0, 255);
    for (const auto& [w, h] : {std::pair{13, 8}, std::pair{4, 3}}) {
        Picture picture;
        picture.width = w;
        picture.height = h;
        picture.rgb.resize(3 * w * h);
        for (auto& v : picture.rgb) v = static_cast<std::uint8_t>(u(rng));
        for (const Case& c : all_cases()) {
            for (const auto& [border, border_name] : k_borders) {
                const Picture out = filter_picture(picture, library_filter(c), border);
                for (int ch = 0; ch < 3; ++ch) {
                    const auto ref =
                        reference(radbake_test::channel(picture, ch), w, h, c, border_name);
                    for (std::size_t p = 0; p < ref.size(); ++p) {
                        ASSERT_EQ(out.rgb[3 * p + ch], radbake_test::reference_store_8bit(ref[p]))
                            << c.name << " " << c.matrix << " " << border_name << " pixel " << p
                            << " reference " << ref[p];
                    }
                }
            }
        }
    }
}

TEST(Convolution, SameBytesForAnyThreadCount) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image image(64, 48);
    for (Rgb& p : image.pixels) p = Rgb(u(rng), u(rng), u(rng));
    Image one;
    {
        tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
        one = filtered(image, "gaussian:2");
    }
    const Image many = filtered(image, "gaussian:2");
    EXPECT_EQ(0,
              std::memcmp(one.pixels.data(), many.pixels.data(), many.pixels.size() * sizeof(Rgb)));
}

}  // namespace
}  // namespace radbake::whitted
