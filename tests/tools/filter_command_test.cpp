// `radbake filter` and `radbake compare --edges` end to end: the files the command writes equal
// the naive reference (tests/whitted/convolution_reference.h) bit for bit on PNG and to 1e-6 on
// EXR, for every kernel and border mode; bad input exits 2 with one line and writes nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "cli.h"
#include "mesh/image.h"
#include "tests/whitted/convolution_reference.h"

namespace radbake {
namespace {

namespace fs = std::filesystem;
using radbake_test::run_radbake;

/// 'path' for the shell (built by appending: GCC 12 warns falsely on "'" + string + "'").
std::string quoted(const fs::path& p) {
    std::string q = "'";
    q += p.string();
    q += '\'';
    return q;
}

/// A kernel as the command takes it, and how the reference computes it.
struct Case {
    std::string arguments;  ///< --kernel ... or --matrix ...
    std::string name;       ///< reference kernel name ("" for a matrix)
    radbake_test::ReferenceKernel matrix;
    bool normalize = false;
};

std::vector<Case> all_cases() {
    std::vector<Case> cases;
    for (const char* k : {"sobel-x", "sobel-y", "sobel", "sharpen", "gaussian", "gaussian:0.8",
                          "gaussian:1.7", "box:1", "box:3", "box:7"}) {
        cases.push_back({std::string("--kernel ") + k, k, {}, false});
    }
    const radbake_test::ReferenceKernel notes{3, {0, -1, 0, -1, 4, 1, 0, -1, 0}};
    cases.push_back({"--matrix '0,-1,0;-1,4,1;0,-1,0'", "", notes, false});
    cases.push_back({"--matrix '0,-1,0;-1,4,1;0,-1,0' --normalize", "", notes, true});
    cases.push_back({"--matrix '0.1,0.2,-0.3;0.05,0.5,0;-0.25,0,0.7'",
                     "",
                     {3, {0.1, 0.2, -0.3, 0.05, 0.5, 0, -0.25, 0, 0.7}},
                     false});
    return cases;
}

const char* const k_borders[] = {"clamp", "zero", "wrap"};

TEST(FilterCommand, PngOutputEqualsTheReferenceBitForBit) {
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> u(0, 255);
    radbake::Picture picture;
    picture.width = 11;
    picture.height = 7;
    picture.rgb.resize(3 * 11 * 7);
    for (auto& v : picture.rgb) v = static_cast<std::uint8_t>(u(rng));
    const fs::path in = radbake_test::scratch_file("in.png");
    radbake::write_png(picture, in);
    int compared = 0;
    for (const Case& c : all_cases()) {
        for (const char* border : k_borders) {
            const fs::path out = radbake_test::scratch_file("out.png");
            const auto run = run_radbake("--quiet filter " + quoted(in) + " " + quoted(out) + " " +
                                         c.arguments + " --border " + border);
            ASSERT_EQ(run.exit_code, 0) << c.arguments << "\n" << run.err;
            const radbake::Picture got = radbake::read_png(out);
            ASSERT_EQ(got.width, picture.width);
            ASSERT_EQ(got.height, picture.height);
            for (int ch = 0; ch < 3; ++ch) {
                const auto ref = radbake_test::reference_filter(
                    radbake_test::channel(picture, ch), picture.width, picture.height, c.name,
                    border, c.matrix, c.normalize);
                for (std::size_t p = 0; p < ref.size(); ++p) {
                    ASSERT_EQ(got.rgb[3 * p + ch], radbake_test::reference_store_8bit(ref[p]))
                        << c.arguments << " --border " << border << " pixel " << p;
                    ++compared;
                }
            }
        }
    }
    EXPECT_EQ(compared, 13 * 3 * 11 * 7 * 3);
}

TEST(FilterCommand, ExrOutputEqualsTheReferenceTo1e6) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0.0f, 20.0f);
    radbake::Image image(10, 6);
    for (auto& p : image.pixels) p = Rgb(u(rng), u(rng), u(rng));
    const fs::path in = radbake_test::scratch_file("in.exr");
    radbake::write_exr(image, in);
    double worst = 0;
    for (const Case& c : all_cases()) {
        for (const char* border : k_borders) {
            const fs::path out = radbake_test::scratch_file("out.exr");
            const auto run = run_radbake("--quiet filter " + quoted(in) + " " + quoted(out) + " " +
                                         c.arguments + " --border " + border);
            ASSERT_EQ(run.exit_code, 0) << c.arguments << "\n" << run.err;
            const radbake::Image got = radbake::read_exr(out);
            ASSERT_EQ(got.width, image.width);
            for (int ch = 0; ch < 3; ++ch) {
                const auto ref = radbake_test::reference_filter(radbake_test::channel(image, ch),
                                                                image.width, image.height, c.name,
                                                                border, c.matrix, c.normalize);
                for (std::size_t p = 0; p < ref.size(); ++p) {
                    const double error =
                        std::abs(got.pixels[p][ch] - ref[p]) / std::max(1.0, std::abs(ref[p]));
                    worst = std::max(worst, error);
                    ASSERT_LE(error, 1e-6) << c.arguments << " --border " << border;
                }
            }
        }
    }
    std::printf("worst relative EXR difference from the reference: %.3g\n", worst);
}

TEST(FilterCommand, ExrToPngIsToneMappedLikeRender) {
    radbake::Image image(4, 4);
    for (auto& p : image.pixels) p = Rgb(0.2f, 0.5f, 2.0f);
    const fs::path in = radbake_test::scratch_file("flat.exr");
    const fs::path out = radbake_test::scratch_file("flat.png");
    radbake::write_exr(image, in);
    const auto run = run_radbake("filter " + quoted(in) + " " + quoted(out) + " --kernel gaussian");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_NE(run.out.find("gaussian"), std::string::npos) << run.out;
    const radbake::Picture got = radbake::read_png(out);
    const radbake::Picture expected = radbake::to_srgb(image, 0.0f);
    EXPECT_EQ(got.rgb, expected.rgb);
}

TEST(FilterCommand, HelpNamesTheKernelsAndBorders) {
    const auto run = run_radbake("filter --help");
    EXPECT_EQ(run.exit_code, 0);
    for (const char* word : {"sobel-x", "sobel-y", "sharpen", "gaussian:SIGMA", "box:N", "--matrix",
                             "--border", "clamp", "wrap", "--normalize"}) {
        EXPECT_NE(run.out.find(word), std::string::npos) << word << "\n" << run.out;
    }
}

TEST(FilterCommand, BadInputExitsTwoWithOneLineAndWritesNothing) {
    radbake::Picture picture;
    picture.width = 3;
    picture.height = 3;
    picture.rgb.assign(27, 100);
    const fs::path png = radbake_test::scratch_file("ok.png");
    radbake::write_png(picture, png);
    const fs::path text_png = radbake_test::scratch_file("text.png");
    std::ofstream(text_png) << "not a picture\n";
    const fs::path out = radbake_test::scratch_file("never.png");
    const std::string io = quoted(png) + " " + quoted(out);
    struct Bad {
        std::string arguments;
        std::string named;  ///< the file or option the message must name
    };
    const std::vector<Bad> cases = {
        {quoted(radbake_test::scratch_file("missing.png")) + " " + quoted(out) + " --kernel sobel",
         "missing.png"},
        {quoted(text_png) + " " + quoted(out) + " --kernel sobel", "text.png"},
        {io + " --kernel laplace", "--kernel"},
        {io + " --kernel gaussian:0", "--kernel"},
        {io + " --kernel box:4", "--kernel"},
        {io + " --matrix '1,2;3,4'", "--matrix"},
        {io + " --matrix '1,2,3;4,5,6'", "--matrix"},
        {io + " --kernel sobel --normalize", "--normalize"},
        {io + " --kernel sobel-x --normalize", "--normalize"},
        {io + " --kernel sharpen --border mirror", "--border"},
        {io + " --kernel sharpen --matrix '1'", "--matrix"},
        {io, "--kernel"},
        {quoted(png) + " " + quoted(radbake_test::scratch_file("out.tif")) + " --kernel sobel",
         "out.tif"},
        {quoted(png) + " " + quoted(radbake_test::scratch_file("out.exr")) + " --kernel sobel",
         "out.exr"},
        {quoted(png) + " " + quoted(radbake_test::scratch_dir() / "no-such-dir" / "o.png") +
             " --kernel sobel",
         "o.png"},
    };
    for (const Bad& bad : cases) {
        const auto run = run_radbake("filter " + bad.arguments);
        EXPECT_EQ(run.exit_code, 2) << bad.arguments << "\n" << run.err;
        // One line (CLI11's usage errors too: main gives them radbake's one-line form).
        EXPECT_EQ(radbake_test::line_count(run.err), 1) << bad.arguments << "\n" << run.err;
        EXPECT_NE(run.err.find(bad.named), std::string::npos) << bad.arguments << "\n" << run.err;
        EXPECT_EQ(run.out, "") << bad.arguments;
    }
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(radbake_test::scratch_file("out.exr")));
    for (const auto& entry : fs::directory_iterator(radbake_test::scratch_dir())) {
        EXPECT_EQ(entry.path().string().find("never"), std::string::npos) << entry.path();
    }
}

double relmse_of(const std::string& json_text) {
    return nlohmann::json::parse(json_text)["relmse"].get<double>();
}

TEST(CompareEdges, ABlurredShadowEdgeShowsAsANumber) {
    // A lit floor (1.0) with a sharp shadow (0.1) on its right half, and the same edge blurred
    // over a few pixels as a coarse bake would draw it.
    radbake::Image sharp(32, 16);
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 32; ++x) sharp.at(x, y) = Rgb::Constant(x < 16 ? 1.0f : 0.1f);
    }
    const fs::path sharp_path = radbake_test::scratch_file("sharp.exr");
    const fs::path blurred_path = radbake_test::scratch_file("blurred.exr");
    radbake::write_exr(sharp, sharp_path);
    ASSERT_EQ(run_radbake("-q filter " + quoted(sharp_path) + " " + quoted(blurred_path) +
                          " --kernel gaussian:2")
                  .exit_code,
              0);
    const std::string pair = quoted(blurred_path) + " " + quoted(sharp_path);
    const auto plain = run_radbake("compare " + pair + " --json");
    const auto edges = run_radbake("compare " + pair + " --json --edges");
    const auto same =
        run_radbake("compare " + quoted(sharp_path) + " " + quoted(sharp_path) + " --json --edges");
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    ASSERT_EQ(edges.exit_code, 0) << edges.err;
    ASSERT_EQ(same.exit_code, 0) << same.err;
    const double plain_relmse = relmse_of(plain.out);
    const double edges_relmse = relmse_of(edges.out);
    std::printf("blurred shadow edge: relMSE %.4g, relMSE of Sobel magnitudes %.4g\n", plain_relmse,
                edges_relmse);
    EXPECT_EQ(relmse_of(same.out), 0.0);
    EXPECT_GT(edges_relmse, 10 * plain_relmse);
    EXPECT_GT(edges_relmse, 0.1);
    // --max-relmse applies to the edge metrics too.
    EXPECT_EQ(run_radbake("-q compare " + pair + " --edges --max-relmse 0.05").exit_code, 1);
}

}  // namespace
}  // namespace radbake
