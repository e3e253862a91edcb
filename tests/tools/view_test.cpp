// render_view on small .vtp fixtures: the true-colour view is the renderer's tone map of the
// radiance seen from the scene camera (lamp brightest, where the camera puts it; back sides show
// the back radiosity), edges and the scalar bar show up, false colour follows the colour map on
// linear and log scales, automatic framing frames the bake, and bad input is an InputError.
#include "tools/view/view.h"

#include <gtest/gtest.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "scratch.h"
#include "view_fixture.h"
#include "view_png.h"

namespace fs = std::filesystem;
using radbake::Point3;
using radbake::Rgb;
using radbake::Vec3;
using radbake::test::Rgb8Image;
using radbake::tools::ViewColouring;
using radbake::tools::ViewOptions;
using radbake::tools::ViewShading;

namespace {

constexpr auto scratch = radbake_test::scratch_file;

const fs::path& cornell_vtp() {
    static const fs::path path = [] {
        const fs::path p = scratch("cornell.vtp");
        radbake::test::write_fixture_vtp(radbake::test::cornell_fixture(), p);
        return p;
    }();
    return path;
}

Rgb8Image render(ViewOptions options, const std::string& name) {
    const fs::path png = scratch(name);
    fs::remove(png);
    options.png = png;
    radbake::tools::render_view(options);
    return radbake::test::read_png_rgb(png);
}

ViewOptions cornell_options() {
    ViewOptions o;
    o.vtp = cornell_vtp();
    o.camera = radbake::test::cornell_camera();
    return o;
}

std::size_t count_differing(const Rgb8Image& a, const Rgb8Image& b) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.rgb.size(); i += 3) {
        if (a.rgb[i] != b.rgb[i] || a.rgb[i + 1] != b.rgb[i + 1] || a.rgb[i + 2] != b.rgb[i + 2]) {
            ++n;
        }
    }
    return n;
}

bool near(const std::array<int, 3>& p, const std::array<int, 3>& q, int tolerance) {
    for (int c = 0; c < 3; ++c) {
        if (std::abs(p[c] - q[c]) > tolerance) return false;
    }
    return true;
}

// Background of the view, 255 * (0.16, 0.17, 0.19).
bool is_background(const std::array<int, 3>& p) { return near(p, {41, 43, 48}, 1); }

constexpr std::array<int, 3> k_viridis_low = {0x44, 0x01, 0x54};
constexpr std::array<int, 3> k_viridis_mid = {0x21, 0x91, 0x8c};
constexpr std::array<int, 3> k_viridis_high = {0xfd, 0xe7, 0x25};

// One quad in the z = 0 plane, front facing -z (towards a camera at z < 0).
radbake::test::FixtureQuad facing_quad(float x0, float x1, Rgb radiance, Rgb back = Rgb::Zero()) {
    radbake::test::FixtureQuad q;
    q.corners = {Point3(x1, -1, 0), Point3(x0, -1, 0), Point3(x0, 1, 0), Point3(x1, 1, 0)};
    q.radiance = radiance;
    q.back_radiance = back;
    q.grid = 1;
    return q;
}

radbake::mesh::Camera camera_at(Point3 position, int width, int height, float fov_y) {
    radbake::mesh::Camera c;
    c.position = position;
    c.look_at = Point3(0, 0, 0);
    c.up = Vec3(0, 1, 0);
    c.fov_y_degrees = fov_y;
    c.width = width;
    c.height = height;
    return c;
}

std::array<int, 3> expected_srgb(const Rgb& radiance, float exposure_ev) {
    radbake::Image one(1, 1);
    one.pixels[0] = radiance;
    const auto p = radbake::to_srgb(one, exposure_ev);
    return {p.rgb[0], p.rgb[1], p.rgb[2]};
}

/// The view of a .vtp holding one facing quad with these radiances, from z = -5 (its front).
ViewOptions one_quad(const std::string& name, Rgb front, Rgb back) {
    const fs::path vtp = scratch(name);
    radbake::test::write_fixture_vtp({facing_quad(-1, 1, front, back)}, vtp);
    ViewOptions o;
    o.vtp = vtp;
    o.camera = camera_at(Point3(0, 0, -5), 64, 64, 40.0f);
    return o;
}

}  // namespace

TEST(View, TrueColourShowsTheLampBrightestWhereTheSceneCameraPutsIt) {
    REQUIRE_DISPLAY();
    const Rgb8Image image = render(cornell_options(), "true.png");
    ASSERT_EQ(image.width, 256);
    ASSERT_EQ(image.height, 256);
    EXPECT_GT(image.distinct_colours(), 30u);

    // Where the pinhole projection of docs/design.md puts the lamp, the picture is brightest.
    const auto lamp = radbake::test::check_lamp(image, radbake::test::cornell_camera());
    ASSERT_GT(lamp.outline_area, 100.0);
    EXPECT_TRUE(lamp.brightest_on_lamp);
    // The lamp clamps to white; the brightest wall stays well below it.
    EXPECT_GT(lamp.dimmest_inside, 250.0);
    EXPECT_LT(lamp.brightest_outside, 0.9 * lamp.dimmest_inside);

    // docs/design.md: with this camera the red wall is on the left, the green one on the right.
    double red_left = 0.0, green_right = 0.0;
    int n = 0;
    for (int y = 80; y < 180; ++y) {
        for (int x = 4; x < 24; ++x, ++n) {
            const auto l = image.at(x, y);
            const auto r = image.at(image.width - 1 - x, y);
            red_left += l[0] - l[1];
            green_right += r[1] - r[0];
        }
    }
    EXPECT_GT(red_left / n, 40.0);
    EXPECT_GT(green_right / n, 20.0);
}

TEST(View, TrueColourIsTheRenderersToneMapOnBothSides) {
    REQUIRE_DISPLAY();
    const Rgb front(0.2f, 0.5f, 0.05f), back(0.3f, 0.3f, 0.3f);
    ViewOptions o = one_quad("one_quad.vtp", front, back);
    o.shading = ViewShading::flat;
    for (float ev : {0.0f, 1.5f, -2.0f}) {
        o.exposure_ev = ev;
        const Rgb8Image image = render(o, "one_quad_front.png");
        const auto want = expected_srgb(front, ev);
        EXPECT_TRUE(near(image.at(32, 32), want, 1))
            << "EV " << ev << ": got " << image.at(32, 32)[0] << " " << image.at(32, 32)[1] << " "
            << image.at(32, 32)[2] << ", want " << want[0] << " " << want[1] << " " << want[2];
    }
    // From behind: the back side's radiance, B_back / pi.
    o.exposure_ev = 0.0f;
    o.camera = camera_at(Point3(0, 0, 5), 64, 64, 40.0f);
    const Rgb8Image behind = render(o, "one_quad_back.png");
    EXPECT_TRUE(near(behind.at(32, 32), expected_srgb(back, 0.0f), 1));
}

// Smooth true colour shows the point array `radiance` (the bake's vertex radiance): the fixture
// gives each triangle's corners 0.8, 1.0 and 1.2 times the cell's radiance, so the quad's
// colours spread from to_srgb(0.8 L) to to_srgb(1.2 L), where flat shading shows one colour.
// The fixture has no point `radiance_back`: the back stays flat.
TEST(View, SmoothTrueColourInterpolatesTheVertexRadiance) {
    REQUIRE_DISPLAY();
    const Rgb front(0.1f, 0.4f, 0.05f), back(0.3f, 0.3f, 0.3f);
    ViewOptions o = one_quad("one_quad_smooth.vtp", front, back);
    const auto green_range = [](const Rgb8Image& image) {
        int lo = 255, hi = 0;
        for (int y = 0; y < image.height; ++y) {
            for (int x = 0; x < image.width; ++x) {
                if (is_background(image.at(x, y))) continue;
                lo = std::min(lo, image.at(x, y)[1]);
                hi = std::max(hi, image.at(x, y)[1]);
            }
        }
        return hi - lo;
    };
    const int spread = expected_srgb(1.2f * front, 0.0f)[1] - expected_srgb(0.8f * front, 0.0f)[1];
    ASSERT_GT(spread, 20);
    const Rgb8Image smooth = render(o, "one_quad_smooth.png");
    EXPECT_GT(green_range(smooth), spread * 3 / 4);
    o.shading = ViewShading::flat;
    EXPECT_LE(green_range(render(o, "one_quad_flat.png")), 1);
    o.shading = ViewShading::smooth;
    o.camera = camera_at(Point3(0, 0, 5), 64, 64, 40.0f);
    EXPECT_TRUE(
        near(render(o, "one_quad_smooth_back.png").at(32, 32), expected_srgb(back, 0.0f), 1));
}

TEST(View, EdgesDrawDarkLinesOverThePatches) {
    REQUIRE_DISPLAY();
    const Rgb8Image plain = render(cornell_options(), "plain.png");
    ViewOptions o = cornell_options();
    o.edges = true;
    const Rgb8Image edged = render(o, "edges.png");
    const std::size_t total = std::size_t(plain.width) * plain.height;
    std::size_t differing = 0, darker = 0;
    for (int y = 0; y < plain.height; ++y) {
        for (int x = 0; x < plain.width; ++x) {
            const auto a = plain.at(x, y), b = edged.at(x, y);
            if (a == b) continue;
            ++differing;
            if (b[0] + b[1] + b[2] < a[0] + a[1] + a[2]) ++darker;
        }
    }
    // 6 x 6 cells of two triangles per wall: lines cover a few percent of the picture, not all.
    EXPECT_GT(differing, total / 50);
    EXPECT_LT(differing, total / 2);
    EXPECT_GT(darker, differing * 9 / 10);
}

TEST(View, FalseColourHasAScalarBar) {
    REQUIRE_DISPLAY();
    ViewOptions o = cornell_options();
    o.colouring = ViewColouring::false_colour;
    o.log_scale = true;
    const Rgb8Image with_bar = render(o, "false_bar.png");
    o.scalar_bar = false;
    const Rgb8Image without = render(o, "false_nobar.png");
    // The bar's box: x from 5% to 95% of the width, 44 px tall (the minimum) above a 1% margin.
    const int bx0 = 13, bx1 = 243, by0 = 256 - 3 - 44, by1 = 256 - 3;
    std::size_t in_box = 0, differ_in_box = 0, differ_outside = 0, low = 0, high = 0;
    for (int y = 0; y < 256; ++y) {
        for (int x = 0; x < 256; ++x) {
            const bool differ = with_bar.at(x, y) != without.at(x, y);
            const bool box = x >= bx0 && x <= bx1 && y >= by0 && y <= by1;
            const bool near_box = x >= bx0 - 3 && x <= bx1 + 3 && y >= by0 - 3 && y <= by1 + 3;
            if (box) {
                ++in_box;
                differ_in_box += differ;
                low += near(with_bar.at(x, y), k_viridis_low, 6);
                high += near(with_bar.at(x, y), k_viridis_high, 6);
            } else if (!near_box) {
                differ_outside += differ;
            }
        }
    }
    EXPECT_GT(differ_in_box, in_box / 3);
    EXPECT_EQ(differ_outside, 0u);
    // Both ends of the colour map are on the bar (the floor under it is neither).
    EXPECT_GT(low, 5u);
    EXPECT_GT(high, 5u);
    EXPECT_GT(with_bar.distinct_colours(), 30u);
}

TEST(View, FalseColourFollowsTheColourMapLinearAndLog) {
    REQUIRE_DISPLAY();
    // Three grey quads of luminance 1, 10 and 100 side by side.
    const fs::path vtp = scratch("three_quads.vtp");
    radbake::test::write_fixture_vtp(
        {facing_quad(-3, -1, Rgb::Constant(1.0f)), facing_quad(-1, 1, Rgb::Constant(10.0f)),
         facing_quad(1, 3, Rgb::Constant(100.0f))},
        vtp);
    ViewOptions o;
    o.vtp = vtp;
    o.camera = camera_at(Point3(0, 0, -10), 192, 64, 30.0f);
    o.colouring = ViewColouring::false_colour;
    o.scalar_bar = false;
    auto pixel_of = [&](const Rgb8Image& image, float x) {
        const auto p = radbake::test::project(*o.camera, Point3(x, 0, 0));
        return image.at(int(p.x()), int(p.y()));
    };
    const Rgb8Image linear = render(o, "three_linear.png");
    EXPECT_TRUE(near(pixel_of(linear, -2.0f), k_viridis_low, 3));
    EXPECT_TRUE(near(pixel_of(linear, 2.0f), k_viridis_high, 3));
    // 10 is 9/99 of the way: between the first two of viridis' nine stops.
    const auto middle = pixel_of(linear, 0.0f);
    EXPECT_TRUE(near(middle, {70, 33, 110}, 6))
        << middle[0] << " " << middle[1] << " " << middle[2];

    o.log_scale = true;
    const Rgb8Image log = render(o, "three_log.png");
    EXPECT_TRUE(near(pixel_of(log, -2.0f), k_viridis_low, 3));
    EXPECT_TRUE(near(pixel_of(log, 0.0f), k_viridis_mid, 4));
    EXPECT_TRUE(near(pixel_of(log, 2.0f), k_viridis_high, 3));
}

TEST(View, PointArrayIsInterpolatedAcrossPatches) {
    REQUIRE_DISPLAY();
    ViewOptions o = cornell_options();
    o.colouring = ViewColouring::false_colour;
    o.scalar_bar = false;
    o.array = "cell:radiance";
    const Rgb8Image cells = render(o, "cells.png");
    o.array = "point:radiance";
    const Rgb8Image points = render(o, "points.png");
    EXPECT_GT(points.distinct_colours(), cells.distinct_colours());
    EXPECT_GT(count_differing(cells, points), std::size_t(256 * 256 / 4));
}

TEST(View, AutomaticFramingShowsTheWholeBake) {
    REQUIRE_DISPLAY();
    ViewOptions o;
    o.vtp = cornell_vtp();
    o.width = 320;
    o.height = 240;
    for (double azimuth : {0.0, 180.0}) {
        o.azimuth_degrees = azimuth;
        const Rgb8Image image = render(o, "auto.png");
        ASSERT_EQ(image.width, 320);
        ASSERT_EQ(image.height, 240);
        int x0 = image.width, x1 = -1, y0 = image.height, y1 = -1;
        for (int y = 0; y < image.height; ++y) {
            for (int x = 0; x < image.width; ++x) {
                if (is_background(image.at(x, y))) continue;
                x0 = std::min(x0, x);
                x1 = std::max(x1, x);
                y0 = std::min(y0, y);
                y1 = std::max(y1, y);
            }
        }
        // All of the box is in the picture, and it fills a good part of it.
        EXPECT_GT(x0, 0) << "azimuth " << azimuth;
        EXPECT_LT(x1, image.width - 1);
        EXPECT_GT(y0, 0);
        EXPECT_LT(y1, image.height - 1);
        EXPECT_GT(y1 - y0, image.height / 2);
        const double centre = image.brightness(image.width / 2, image.height / 2);
        if (azimuth == 0.0) {
            EXPECT_GT(centre, 60.0);  // the lit front of the back wall, through the open side
        } else {
            EXPECT_LT(centre, 3.0);  // the unlit outside of the back wall
        }
    }
}

TEST(View, WindowKeysSwitchColouringEdgesAndScale) {
    REQUIRE_DISPLAY();
    ViewOptions o = cornell_options();
    const Rgb8Image plain = render(o, "keys_plain.png");
    o.edges = true;
    const Rgb8Image edges = render(o, "keys_edges.png");
    o.edges = false;
    o.colouring = ViewColouring::false_colour;
    const Rgb8Image false_linear = render(o, "keys_false.png");
    o.log_scale = true;
    const Rgb8Image false_log = render(o, "keys_false_log.png");
    ASSERT_GT(count_differing(plain, false_linear), 0u);
    ASSERT_GT(count_differing(false_linear, false_log), 0u);

    struct Case {
        const char* keys;
        const Rgb8Image* expected;
    };
    for (const Case& c : {Case{"e", &edges}, Case{"ee", &plain}, Case{"c", &false_linear},
                          Case{"cc", &plain}, Case{"cl", &false_log}, Case{"lc", &false_log},
                          Case{"cll", &false_linear}, Case{"clc", &plain}}) {
        ViewOptions k = cornell_options();
        k.keys = c.keys;
        const Rgb8Image got = render(k, "keys.png");
        EXPECT_EQ(count_differing(got, *c.expected), 0u) << "keys \"" << c.keys << "\"";
    }
    // 'l' where nothing is positive keeps the linear scale rather than failing: the picture is
    // the linear one, pixel for pixel.
    ViewOptions k = cornell_options();
    k.colouring = ViewColouring::false_colour;
    k.array = "radiosity_back";
    const Rgb8Image zero_linear = render(k, "keys_zero_linear.png");
    k.keys = "l";
    EXPECT_EQ(count_differing(render(k, "keys_zero.png"), zero_linear), 0u);
    EXPECT_GT(count_differing(zero_linear, false_linear), 0u);  // another array is shown
    k.keys = "x";
    EXPECT_THROW(render(k, "keys_bad.png"), radbake::InputError);
}

TEST(View, MissingFileIsInputErrorNamingIt) {
    ViewOptions o;
    o.vtp = scratch("does-not-exist.vtp");
    try {
        radbake::tools::render_view(o);
        FAIL() << "expected InputError";
    } catch (const radbake::InputError& e) {
        EXPECT_NE(std::string(e.what()).find(o.vtp.string()), std::string::npos) << e.what();
    }
}

TEST(View, MalformedFilesAreInputErrors) {
    const fs::path text = scratch("garbage.vtp");
    std::ofstream(text) << "this is not XML\n";
    const fs::path wrong_type = scratch("image.vtp");
    std::ofstream(wrong_type) << "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" "
                                 "version=\"0.1\"><ImageData></ImageData></VTKFile>\n";
    // The fixture cut in half: the XML never closes.
    const fs::path cut = scratch("cut.vtp");
    {
        std::ifstream in(cornell_vtp(), std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
        std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    }
    // Well-formed but empty: no patches to show.
    const fs::path empty = scratch("empty.vtp");
    {
        vtkNew<vtkPolyData> nothing;
        vtkNew<vtkXMLPolyDataWriter> writer;
        writer->SetFileName(empty.c_str());
        writer->SetInputData(nothing);
        ASSERT_EQ(writer->Write(), 1);
    }
    for (const fs::path& bad : {text, wrong_type, cut, empty}) {
        ViewOptions o;
        o.vtp = bad;
        o.png = scratch("never.png");
        try {
            radbake::tools::render_view(o);
            ADD_FAILURE() << bad << ": expected InputError";
        } catch (const radbake::InputError& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find(bad.string()), std::string::npos) << what;
            EXPECT_EQ(what.find('\n'), std::string::npos) << what;
        }
        EXPECT_FALSE(fs::exists(scratch("never.png")));
    }
}

TEST(View, UnusableArraysAreInputErrors) {
    ViewOptions o;
    o.vtp = cornell_vtp();
    o.png = scratch("never.png");
    o.colouring = ViewColouring::false_colour;
    o.array = "radiosty";
    try {
        radbake::tools::render_view(o);
        ADD_FAILURE() << "expected InputError";
    } catch (const radbake::InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("radiosty"), std::string::npos) << what;
        EXPECT_NE(what.find("radiosity_back"), std::string::npos) << what;  // lists the arrays
    }
    // The outer sides are unlit: nothing positive to put on a log scale.
    o.array = "radiosity_back";
    o.log_scale = true;
    EXPECT_THROW(radbake::tools::render_view(o), radbake::InputError);
    // A file without cell radiance cannot be shown in true colour.
    const fs::path no_radiance = scratch("no_radiance.vtp");
    {
        vtkNew<vtkXMLPolyDataReader> reader;
        reader->SetFileName(cornell_vtp().c_str());
        reader->Update();
        reader->GetOutput()->GetCellData()->RemoveArray("radiance");
        vtkNew<vtkXMLPolyDataWriter> writer;
        writer->SetFileName(no_radiance.c_str());
        writer->SetInputData(reader->GetOutput());
        ASSERT_EQ(writer->Write(), 1);
    }
    ViewOptions t;
    t.vtp = no_radiance;
    t.png = scratch("never.png");
    try {
        radbake::tools::render_view(t);
        ADD_FAILURE() << "expected InputError";
    } catch (const radbake::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("radiance"), std::string::npos) << e.what();
    }
}

TEST(View, ScalarBarTitleNamesArrayQuantityAndUnit) {
    using radbake::tools::false_colour_title;
    EXPECT_EQ(false_colour_title("radiance", 3, false), "luminance of radiance [W/(sr m^2)]");
    EXPECT_EQ(false_colour_title("point:radiosity", 3, true),
              "luminance of point:radiosity [W/m^2], log scale");
    EXPECT_EQ(false_colour_title("area", 1, false), "area [scene units^2]");
    EXPECT_EQ(false_colour_title("custom", 1, false), "custom");
}
