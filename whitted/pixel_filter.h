#pragma once
// Pixel reconstruction filters, with the shapes and radii of Mitsuba 3's rfilters. Both
// renderers splat each sample into every pixel whose centre lies within the filter's radius
// (whitted/film.h), weighted by the filter, and divide by the sum of the weights.
namespace radbake::whitted {

enum class PixelFilterKind {
    box,       ///< 1 on [-0.5, 0.5): each sample counts for its own pixel only
    tent,      ///< max(0, 1 - |x|), radius 1
    gaussian,  ///< exp(-x^2 / (2 sigma^2)) - exp(-r^2 / (2 sigma^2)), sigma 0.5, radius r = 4 sigma
    mitchell,  ///< Mitchell and Netravali (1988) cubic, B = C = 1/3, radius 2
};

/// A separable filter: the weight of a sample at offset (dx, dy) pixels from a pixel centre is
/// weight(dx) * weight(dy). Weights are not normalised (the film divides by their sum).
class PixelFilter {
public:
    explicit PixelFilter(PixelFilterKind kind = PixelFilterKind::box);

    PixelFilterKind kind() const { return m_kind; }
    /// Half-width of the support in pixels: weight(x) = 0 for |x| >= radius.
    float radius() const { return m_radius; }
    /// Pixels a sample reaches beyond its own on each side: ceil(radius - 0.5).
    int border() const { return m_border; }
    /// One-dimensional weight at x pixels from a pixel centre.
    float weight(float x) const;

private:
    PixelFilterKind m_kind;
    float m_radius;
    int m_border;
};

}  // namespace radbake::whitted
