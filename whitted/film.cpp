#include "whitted/film.h"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace radbake::whitted {
namespace {

// Filters reach at most this many pixels beyond a sample's own (Mitchell and the Gaussian: 2).
constexpr int k_max_border = 2;

}  // namespace

FilmTile::FilmTile(const PixelFilter& filter, int x0, int y0, int x1, int y1)
    : m_filter(&filter),
      m_x0(x0 - filter.border()),
      m_y0(y0 - filter.border()),
      m_width(x1 - x0 + 2 * filter.border()),
      m_height(y1 - y0 + 2 * filter.border()),
      m_sums(static_cast<std::size_t>(m_width) * m_height * 4, 0.0) {
    if (filter.border() > k_max_border) throw std::logic_error("FilmTile: filter too wide");
}

void FilmTile::add_sample(int x, int y, const Vec2& u, const Rgb& radiance) {
    const int border = m_filter->border();
    if (m_filter->kind() == PixelFilterKind::box) {  // its own pixel, with weight 1
        double* sum = &m_sums[4 * (static_cast<std::size_t>(y - m_y0) * m_width + (x - m_x0))];
        for (int c = 0; c < 3; ++c) sum[c] += static_cast<double>(radiance[c]);
        sum[3] += 1.0;
        return;
    }
    // Offsets from the sample to the centres of pixels x - border .. x + border, measured from
    // the sample's own pixel (exact for any image size, unlike x + u - centre).
    std::array<float, 2 * k_max_border + 1> wx{}, wy{};
    for (int k = -border; k <= border; ++k) {
        wx[static_cast<std::size_t>(k + border)] = m_filter->weight(u.x() - 0.5f - k);
        wy[static_cast<std::size_t>(k + border)] = m_filter->weight(u.y() - 0.5f - k);
    }
    const int bx = x - border - m_x0, by = y - border - m_y0;
    for (int j = 0; j <= 2 * border; ++j) {
        const float w_y = wy[static_cast<std::size_t>(j)];
        if (w_y == 0.0f) continue;
        double* row = &m_sums[4 * (static_cast<std::size_t>(by + j) * m_width + bx)];
        for (int i = 0; i <= 2 * border; ++i) {
            const double w = static_cast<double>(w_y * wx[static_cast<std::size_t>(i)]);
            if (w == 0.0) continue;
            double* sum = row + 4 * i;
            for (int c = 0; c < 3; ++c) sum[c] += w * radiance[c];
            sum[3] += w;
        }
    }
}

Film::Film(int width, int height, const PixelFilter& filter)
    : m_filter(filter),
      m_width(width),
      m_height(height),
      m_sums(static_cast<std::size_t>(width) * height * 4, 0.0) {}

void Film::merge(const FilmTile& tile) {
    const int y_begin = std::max(0, tile.m_y0),
              y_end = std::min(m_height, tile.m_y0 + tile.m_height);
    const int x_begin = std::max(0, tile.m_x0), x_end = std::min(m_width, tile.m_x0 + tile.m_width);
    for (int y = y_begin; y < y_end; ++y) {
        for (int x = x_begin; x < x_end; ++x) {
            const double* from =
                &tile.m_sums[4 * (static_cast<std::size_t>(y - tile.m_y0) * tile.m_width +
                                  (x - tile.m_x0))];
            double* to = &m_sums[4 * (static_cast<std::size_t>(y) * m_width + x)];
            for (int c = 0; c < 4; ++c) to[c] += from[c];
        }
    }
}

Image Film::resolve() const {
    Image image(m_width, m_height);
    for (std::size_t p = 0; p < image.pixels.size(); ++p) {
        const double* sum = &m_sums[4 * p];
        if (sum[3] == 0.0) continue;
        // A multiply by the reciprocal, as the box-filtered mean always was: box renders keep
        // their bytes.
        const double inverse_weight = 1.0 / sum[3];
        for (int c = 0; c < 3; ++c)
            image.pixels[p][c] = static_cast<float>(sum[c] * inverse_weight);
    }
    return image;
}

}  // namespace radbake::whitted
