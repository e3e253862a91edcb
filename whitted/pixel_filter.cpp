#include "whitted/pixel_filter.h"

#include <cmath>

namespace radbake::whitted {
namespace {

constexpr float k_gaussian_sigma = 0.5f;
constexpr float k_mitchell_b = 1.0f / 3.0f, k_mitchell_c = 1.0f / 3.0f;

float radius_of(PixelFilterKind kind) {
    switch (kind) {
        case PixelFilterKind::box:
            return 0.5f;
        case PixelFilterKind::tent:
            return 1.0f;
        case PixelFilterKind::gaussian:
            return 4.0f * k_gaussian_sigma;
        case PixelFilterKind::mitchell:
            return 2.0f;
    }
    return 0.5f;
}

// Mitchell and Netravali (1988), eq. 8: the cubic of |x| on [0, 1) and [1, 2).
float mitchell(float x) {
    constexpr float b = k_mitchell_b, c = k_mitchell_c;
    x = std::fabs(x);
    const float x2 = x * x, x3 = x2 * x;
    if (x < 1.0f) {
        return ((12.0f - 9.0f * b - 6.0f * c) * x3 + (-18.0f + 12.0f * b + 6.0f * c) * x2 +
                (6.0f - 2.0f * b)) /
               6.0f;
    }
    if (x < 2.0f) {
        return ((-b - 6.0f * c) * x3 + (6.0f * b + 30.0f * c) * x2 + (-12.0f * b - 48.0f * c) * x +
                (8.0f * b + 24.0f * c)) /
               6.0f;
    }
    return 0.0f;
}

}  // namespace

PixelFilter::PixelFilter(PixelFilterKind kind)
    : m_kind(kind),
      m_radius(radius_of(kind)),
      m_border(static_cast<int>(std::ceil(m_radius - 0.5f))) {}

float PixelFilter::weight(float x) const {
    switch (m_kind) {
        case PixelFilterKind::box:
            return x >= -0.5f && x < 0.5f ? 1.0f : 0.0f;
        case PixelFilterKind::tent:
            return std::fmax(0.0f, 1.0f - std::fabs(x) / m_radius);
        case PixelFilterKind::gaussian: {
            // Shifted down by its value at the radius so that it reaches 0 there (Mitsuba 3).
            constexpr float alpha = -1.0f / (2.0f * k_gaussian_sigma * k_gaussian_sigma);
            const float bias = std::exp(alpha * m_radius * m_radius);
            return std::fmax(0.0f, std::exp(alpha * x * x) - bias);
        }
        case PixelFilterKind::mitchell:
            return mitchell(x);
    }
    return 0.0f;
}

}  // namespace radbake::whitted
