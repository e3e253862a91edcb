#include "whitted/sky_light.h"

#include <algorithm>
#include <cmath>

#include "mesh/sampling.h"

namespace radbake::whitted {
namespace {

/// Index of the first inclusive-CDF entry above u, and u stretched back to [0, 1) within it.
std::pair<int, float> pick(const float* cdf, const float* pdf, int n, float u) {
    const float* it = std::upper_bound(cdf, cdf + n, u);
    const int i = std::min(static_cast<int>(it - cdf), n - 1);
    const float low = i == 0 ? 0.0f : cdf[i - 1];
    const float rest = pdf[i] > 0.0f ? (u - low) / pdf[i] : 0.5f;
    return {i, std::clamp(rest, 0.0f, 0x1.fffffep-1f)};
}

}  // namespace

SkyLight::SkyLight(const mesh::Sky& sky) : m_sky(&sky) {
    if (sky.kind == mesh::Sky::Kind::constant) {
        if ((sky.radiance * sky.scale > 0.0f).any()) m_total = 1.0;
        return;
    }
    if (sky.kind != mesh::Sky::Kind::map || !(sky.scale > 0.0f)) return;
    const int w = sky.map.width, h = sky.map.height;
    m_column_cdf.resize(static_cast<std::size_t>(w) * h);
    m_column_pdf.resize(static_cast<std::size_t>(w) * h);
    std::vector<double> row_weight(static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y) {
        // sin(theta) at the row's centre: the solid angle of its pixels.
        const double sin_theta = std::sin(k_pi * (y + 0.5) / h);
        double sum = 0.0;
        std::vector<double> weight(static_cast<std::size_t>(w));
        for (int x = 0; x < w; ++x) {
            weight[x] = std::max(0.0f, luminance(sky.map.at(x, y))) * sin_theta;
            sum += weight[x];
        }
        double running = 0.0;
        const std::size_t row = static_cast<std::size_t>(y) * w;
        for (int x = 0; x < w; ++x) {
            running += weight[x];
            m_column_cdf[row + x] = sum > 0.0 ? static_cast<float>(running / sum) : (x + 1.0f) / w;
            m_column_pdf[row + x] = sum > 0.0 ? static_cast<float>(weight[x] / sum) : 1.0f / w;
        }
        m_column_cdf[row + w - 1] = 1.0f;
        row_weight[y] = sum;
        m_total += sum;
    }
    if (!(m_total > 0.0)) return;
    double running = 0.0;
    for (int y = 0; y < h; ++y) {
        running += row_weight[y];
        m_row_cdf.push_back(static_cast<float>(running / m_total));
        m_row_pdf.push_back(static_cast<float>(row_weight[y] / m_total));
    }
    m_row_cdf.back() = 1.0f;
}

float SkyLight::uv_density(int x, int y) const {
    const std::size_t w = static_cast<std::size_t>(m_sky->map.width);
    return m_row_pdf[y] * m_column_pdf[y * w + x] * static_cast<float>(w * m_sky->map.height);
}

std::optional<SkySample> SkyLight::sample(const Vec2& u) const {
    if (!can_sample()) return std::nullopt;
    SkySample s;
    if (m_sky->kind == mesh::Sky::Kind::constant) {
        s.direction = sample_uniform_sphere(u);
        s.pdf = k_uniform_sphere_pdf;
        s.radiance = m_sky->radiance * m_sky->scale;
        return s;
    }
    const int w = m_sky->map.width, h = m_sky->map.height;
    const auto [y, fy] = pick(m_row_cdf.data(), m_row_pdf.data(), h, u.y());
    const std::size_t row = static_cast<std::size_t>(y) * w;
    const auto [x, fx] = pick(m_column_cdf.data() + row, m_column_pdf.data() + row, w, u.x());
    const Vec2 uv((static_cast<float>(x) + fx) / static_cast<float>(w),
                  (static_cast<float>(y) + fy) / static_cast<float>(h));
    const Vec3 local = mesh::sky_direction_from_uv(uv);
    const float sin_theta = std::sqrt(local.x() * local.x() + local.z() * local.z());
    if (!(sin_theta > 0.0f)) return std::nullopt;
    s.direction = unit_vector(m_sky->world_from_local(local));
    // dw = 2 pi^2 sin(theta) du dv.
    s.pdf = uv_density(x, y) / (2.0f * k_pi * k_pi * sin_theta);
    if (!(s.pdf > 0.0f)) return std::nullopt;
    s.radiance = m_sky->map.at(x, y) * m_sky->scale;
    return s;
}

float SkyLight::pdf(const Vec3& direction) const {
    if (!can_sample()) return 0.0f;
    if (m_sky->kind == mesh::Sky::Kind::constant) return k_uniform_sphere_pdf;
    const Vec3 local = m_sky->local_from_world(direction);
    const float sin_theta = std::sqrt(local.x() * local.x() + local.z() * local.z());
    if (!(sin_theta > 0.0f)) return 0.0f;
    const Eigen::Vector2i p = mesh::sky_pixel_from_uv(mesh::sky_uv_from_direction(local),
                                                      m_sky->map.width, m_sky->map.height);
    return uv_density(p.x(), p.y()) / (2.0f * k_pi * k_pi * sin_theta);
}

}  // namespace radbake::whitted
