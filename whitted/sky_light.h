#pragma once
// The sky as a light the path tracer samples (docs/sky.md): a constant sky uniformly over the
// sphere, a map in proportion to luminance x sin(theta) per pixel (a 2D piecewise-constant
// table, marginal over rows then conditional over columns; pbrt-v3 section 14.2.4).
#include <optional>
#include <vector>

#include "mesh/math.h"
#include "mesh/sky.h"

namespace radbake::whitted {

struct SkySample {
    Vec3 direction = Vec3::Zero();  ///< unit, world, towards the sky
    Rgb radiance = Rgb::Zero();     ///< arriving along -direction, scale included
    float pdf = 0.0f;               ///< solid-angle density
};

/// Sampling tables of a scene's sky, built once. The sky must outlive this object; all queries
/// are const and thread-safe.
class SkyLight {
public:
    explicit SkyLight(const mesh::Sky& sky);

    bool present() const { return m_sky->present(); }
    /// True when sample() can return directions (a sky with some light in it).
    bool can_sample() const { return m_total > 0.0; }
    Rgb radiance(const Vec3& direction) const { return m_sky->radiance_from(direction); }
    /// A direction from the unit-square point u; empty when the sky cannot be sampled or the
    /// point maps onto a pole (density without bound).
    std::optional<SkySample> sample(const Vec2& u) const;
    /// Solid-angle density with which sample() returns `direction` (unit, world).
    float pdf(const Vec3& direction) const;

private:
    /// Density over the unit square (u, v) of the map's pixel (x, y).
    float uv_density(int x, int y) const;

    const mesh::Sky* m_sky;
    double m_total = 0.0;             ///< sum of the table's weights (constant sky: 1)
    std::vector<float> m_row_cdf;     ///< inclusive, height entries, last 1
    std::vector<float> m_row_pdf;     ///< probability of each row
    std::vector<float> m_column_cdf;  ///< per row, inclusive, width entries, last 1
    std::vector<float> m_column_pdf;  ///< per row, probability of each column in it
};

}  // namespace radbake::whitted
