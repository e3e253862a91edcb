// Tests whitted/pixel_filter.cpp: the filters' supports and radii (Mitsuba 3's rfilters), their
// integrals against closed forms, and which of them reproduce a constant by themselves.
#include "whitted/pixel_filter.h"

#include <gtest/gtest.h>

#include <cmath>

namespace radbake::whitted {
namespace {

constexpr PixelFilterKind k_all[] = {PixelFilterKind::box, PixelFilterKind::tent,
                                     PixelFilterKind::gaussian, PixelFilterKind::mitchell};

// Midpoint rule over [-radius, radius] with n cells, in double.
double integral(const PixelFilter& f, int n = 200000) {
    const double r = f.radius(), h = 2.0 * r / n;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += f.weight(static_cast<float>(-r + (i + 0.5) * h));
    return sum * h;
}

TEST(PixelFilter, RadiiAndBordersAreMitsubas) {
    EXPECT_EQ(PixelFilter(PixelFilterKind::box).radius(), 0.5f);
    EXPECT_EQ(PixelFilter(PixelFilterKind::tent).radius(), 1.0f);
    EXPECT_EQ(PixelFilter(PixelFilterKind::gaussian).radius(), 2.0f);  // 4 sigma, sigma 0.5
    EXPECT_EQ(PixelFilter(PixelFilterKind::mitchell).radius(), 2.0f);
    EXPECT_EQ(PixelFilter(PixelFilterKind::box).border(), 0);
    EXPECT_EQ(PixelFilter(PixelFilterKind::tent).border(), 1);
    EXPECT_EQ(PixelFilter(PixelFilterKind::gaussian).border(), 2);
    EXPECT_EQ(PixelFilter(PixelFilterKind::mitchell).border(), 2);
}

TEST(PixelFilter, SupportEndsAtTheRadiusAndIsSymmetric) {
    for (PixelFilterKind kind : k_all) {
        const PixelFilter f(kind);
        const float r = f.radius();
        EXPECT_EQ(f.weight(r), 0.0f) << int(kind);
        EXPECT_EQ(f.weight(r + 0.25f), 0.0f) << int(kind);
        EXPECT_EQ(f.weight(-r - 0.25f), 0.0f) << int(kind);
        EXPECT_GT(f.weight(0.0f), 0.0f) << int(kind);
        if (kind == PixelFilterKind::box) continue;  // [-0.5, 0.5): one end open
        for (float x : {0.1f, 0.37f, 0.5f, 0.9f, 1.3f, 1.75f}) {
            EXPECT_EQ(f.weight(x), f.weight(-x)) << int(kind) << " " << x;
        }
    }
    // The box's half-open interval puts a sample on a pixel edge into exactly one pixel.
    const PixelFilter box(PixelFilterKind::box);
    EXPECT_EQ(box.weight(-0.5f), 1.0f);
    EXPECT_EQ(box.weight(0.5f), 0.0f);
}

TEST(PixelFilter, IntegralsMatchTheClosedForms) {
    // Box, tent (radius 1) and Mitchell-Netravali integrate to 1.
    EXPECT_NEAR(integral(PixelFilter(PixelFilterKind::box)), 1.0, 1e-5);
    EXPECT_NEAR(integral(PixelFilter(PixelFilterKind::tent)), 1.0, 1e-5);
    EXPECT_NEAR(integral(PixelFilter(PixelFilterKind::mitchell)), 1.0, 1e-5);
    // The windowed Gaussian, exp(-x^2 / (2 s^2)) - exp(-r^2 / (2 s^2)) on [-r, r]:
    // s sqrt(2 pi) erf(r / (s sqrt 2)) - 2 r exp(-r^2 / (2 s^2)), s = 0.5, r = 2.
    const double s = 0.5, r = 2.0;
    const double expected = s * std::sqrt(2.0 * M_PI) * std::erf(r / (s * std::sqrt(2.0))) -
                            2.0 * r * std::exp(-r * r / (2.0 * s * s));
    EXPECT_NEAR(integral(PixelFilter(PixelFilterKind::gaussian)), expected, 1e-5);
    EXPECT_NEAR(expected, 1.2519, 1e-4);  // not 1: the film divides by the weights' sum
}

TEST(PixelFilter, BoxTentAndMitchellSumToOneOverPixelCentres) {
    // sum_k w(x - k) = 1 for every x: these reproduce a constant with even sample spacing; the
    // Gaussian's sum ripples, which the film's division by the weights removes.
    for (PixelFilterKind kind :
         {PixelFilterKind::box, PixelFilterKind::tent, PixelFilterKind::mitchell}) {
        const PixelFilter f(kind);
        for (float x = -0.5f; x < 0.5f; x += 0.0625f) {
            double sum = 0.0;
            for (int k = -3; k <= 3; ++k) sum += f.weight(x - static_cast<float>(k));
            EXPECT_NEAR(sum, 1.0, 1e-6) << int(kind) << " at " << x;
        }
    }
    const PixelFilter gaussian(PixelFilterKind::gaussian);
    double at_centre = 0.0, at_edge = 0.0;
    for (int k = -3; k <= 3; ++k) {
        at_centre += gaussian.weight(static_cast<float>(-k));
        at_edge += gaussian.weight(0.5f - static_cast<float>(k));
    }
    EXPECT_GT(std::fabs(at_centre - at_edge), 1e-3);
}

TEST(PixelFilter, MitchellHasNegativeLobesAndKnownValues) {
    const PixelFilter f(PixelFilterKind::mitchell);
    // (6 - 2B) / 6 at 0 and B / 6 at 1 (Mitchell and Netravali 1988, B = 1/3).
    EXPECT_NEAR(f.weight(0.0f), (6.0 - 2.0 / 3.0) / 6.0, 1e-6);
    EXPECT_NEAR(f.weight(1.0f), 1.0 / 18.0, 1e-6);
    EXPECT_LT(f.weight(1.5f), 0.0f);
    // Tent: linear; Gaussian at 0 is 1 - exp(-8).
    EXPECT_NEAR(PixelFilter(PixelFilterKind::tent).weight(0.25f), 0.75f, 1e-7f);
    EXPECT_NEAR(PixelFilter(PixelFilterKind::gaussian).weight(0.0f), 1.0 - std::exp(-8.0), 1e-6);
}

}  // namespace
}  // namespace radbake::whitted
