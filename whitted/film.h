#pragma once
// Splatting samples through a pixel filter, the same bytes for any thread count: each tile of
// the image accumulates its samples, in the order it takes them, into a FilmTile of its own
// that reaches the filter's border beyond the tile; the Film adds the tiles in a fixed order
// (the caller's, by tile index) and divides each pixel's weighted sum by its sum of weights.
#include <vector>

#include "mesh/image.h"
#include "mesh/math.h"
#include "whitted/pixel_filter.h"

namespace radbake::whitted {

/// Weighted radiance sums (double precision) of the samples taken in pixels [x0, x1) x
/// [y0, y1), over that rectangle grown by the filter's border on every side.
class FilmTile {
public:
    FilmTile(const PixelFilter& filter, int x0, int y0, int x1, int y1);

    /// Adds a sample taken at offset u in [0, 1)^2 inside pixel (x, y) of the tile's rectangle
    /// to every pixel whose centre is within the filter's radius. A box-filtered sample adds
    /// its radiance and weight 1 to pixel (x, y) alone.
    void add_sample(int x, int y, const Vec2& u, const Rgb& radiance);

private:
    friend class Film;

    const PixelFilter* m_filter;
    int m_x0, m_y0;  ///< image coordinates of the buffer's first pixel (the border included)
    int m_width, m_height;
    /// Per buffer pixel, row-major: sum of weight * radiance (3 values), then sum of weights.
    std::vector<double> m_sums;
};

class Film {
public:
    Film(int width, int height, const PixelFilter& filter);

    const PixelFilter& filter() const { return m_filter; }
    /// A tile for pixels [x0, x1) x [y0, y1). It refers to this film's filter: the film must
    /// outlive it and stay where it is.
    FilmTile make_tile(int x0, int y0, int x1, int y1) const {
        return FilmTile(m_filter, x0, y0, x1, y1);
    }
    /// Adds a tile's sums (its parts outside the image are dropped). Merge tiles in an order
    /// that does not depend on threads.
    void merge(const FilmTile& tile);
    /// Each pixel's weighted mean: sum(w L) * (1 / sum(w)); black where no weight arrived.
    Image resolve() const;

private:
    PixelFilter m_filter;
    int m_width, m_height;
    std::vector<double> m_sums;  ///< as FilmTile::m_sums over the image
};

}  // namespace radbake::whitted
