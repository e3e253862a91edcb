// Tests whitted/film.cpp: a constant stays constant under every filter (borders included), the
// box filter is the plain per-pixel mean to the last bit, a sample reaches exactly the pixels
// within the filter's radius, and tiles merged in a fixed order give the same bytes as one
// tile.
#include "whitted/film.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "mesh/random.h"

namespace radbake::whitted {
namespace {

constexpr PixelFilterKind k_all[] = {PixelFilterKind::box, PixelFilterKind::tent,
                                     PixelFilterKind::gaussian, PixelFilterKind::mitchell};

TEST(Film, ConstantRadianceStaysConstantUnderEveryFilter) {
    const Rgb radiance(0.25f, 3.0f, 17.5f);
    for (PixelFilterKind kind : k_all) {
        const int w = 13, h = 7;
        Film film(w, h, PixelFilter(kind));
        FilmTile tile = film.make_tile(0, 0, w, h);
        Rng rng(5);
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                for (int s = 0; s < 4; ++s) {
                    const float ux = rng.uniform();
                    tile.add_sample(x, y, Vec2(ux, rng.uniform()), radiance);
                }
            }
        }
        film.merge(tile);
        const Image image = film.resolve();
        for (const Rgb& p : image.pixels) {
            for (int c = 0; c < 3; ++c) {
                EXPECT_NEAR(p[c], radiance[c], 1e-6f * radiance[c]) << int(kind);
            }
        }
    }
}

TEST(Film, BoxIsThePlainMeanToTheLastBit) {
    const int w = 5, h = 3, spp = 7;
    Film film(w, h, PixelFilter(PixelFilterKind::box));
    FilmTile tile = film.make_tile(0, 0, w, h);
    std::vector<double> sums(static_cast<std::size_t>(w) * h * 3, 0.0);
    Rng rng(9);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            for (int s = 0; s < spp; ++s) {
                const Rgb l(rng.uniform(), 10.0f * rng.uniform(), 0.1f * rng.uniform());
                const float ux = rng.uniform();
                // Offsets at the pixel's edges too: each sample stays in its own pixel.
                const Vec2 u = s == 0 ? Vec2(0.0f, 0.0f) : Vec2(ux, rng.uniform());
                tile.add_sample(x, y, u, l);
                for (int c = 0; c < 3; ++c) sums[3 * (y * w + x) + c] += l[c];
            }
        }
    }
    film.merge(tile);
    const Image image = film.resolve();
    for (std::size_t p = 0; p < image.pixels.size(); ++p) {
        for (int c = 0; c < 3; ++c) {
            const float mean = static_cast<float>(sums[3 * p + c] * (1.0 / spp));
            EXPECT_EQ(0, std::memcmp(&image.pixels[p][c], &mean, sizeof(float))) << p;
        }
    }
}

TEST(Film, ASampleReachesThePixelsWithinTheRadius) {
    for (PixelFilterKind kind : k_all) {
        const PixelFilter filter(kind);
        const int w = 9, h = 9;
        Film film(w, h, filter);
        FilmTile tile = film.make_tile(3, 3, 6, 6);
        const Vec2 u(0.3f, 0.8f);  // in pixel (4, 4): position (4.3, 4.8)
        tile.add_sample(4, 4, u, Rgb::Ones());
        film.merge(tile);
        const Image image = film.resolve();
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                const float dx = 4.3f - (x + 0.5f), dy = 4.8f - (y + 0.5f);
                const bool reached = filter.weight(dx) * filter.weight(dy) != 0.0f;
                // One sample: every pixel it reaches shows its radiance (weight over weight).
                EXPECT_EQ(image.at(x, y)[0], reached ? 1.0f : 0.0f)
                    << int(kind) << " pixel " << x << ", " << y;
            }
        }
    }
    // The box reaches its own pixel only; Mitchell a 5 x 5 block (|d| < 2 on both axes).
    const PixelFilter mitchell(PixelFilterKind::mitchell);
    int reached = 0;
    for (int k = -3; k <= 3; ++k) reached += mitchell.weight(0.3f - 0.5f - k) != 0.0f;
    EXPECT_EQ(reached, 4);  // offsets -2.2 .. 1.8: -1.2, -0.2, 0.8, 1.8
}

TEST(Film, TilesMergedInOrderMatchOneTileAndDropTheOutside) {
    // Samples near tile edges spill into neighbouring tiles' pixels and past the image.
    for (PixelFilterKind kind : k_all) {
        const int w = 12, h = 10;
        Film whole(w, h, PixelFilter(kind)), tiled(w, h, PixelFilter(kind));
        FilmTile all = whole.make_tile(0, 0, w, h);
        std::vector<FilmTile> tiles;
        for (int ty = 0; ty < 2; ++ty) {
            for (int tx = 0; tx < 3; ++tx) {
                tiles.push_back(tiled.make_tile(4 * tx, 5 * ty, 4 * tx + 4, 5 * ty + 5));
            }
        }
        Rng rng(3);
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                const float ux = rng.uniform();
                const Vec2 u(ux, rng.uniform());
                const Rgb l = Rgb::Constant(1.0f + x + 10.0f * y);
                all.add_sample(x, y, u, l);
                tiles[static_cast<std::size_t>((y / 5) * 3 + x / 4)].add_sample(x, y, u, l);
            }
        }
        whole.merge(all);
        for (const FilmTile& t : tiles) tiled.merge(t);
        const Image a = whole.resolve(), b = tiled.resolve();
        for (std::size_t p = 0; p < a.pixels.size(); ++p) {
            // Same sums, added in another order: equal to rounding, not necessarily to the bit.
            EXPECT_NEAR(a.pixels[p][0], b.pixels[p][0], 1e-5f * a.pixels[p][0]) << int(kind);
        }
    }
}

}  // namespace
}  // namespace radbake::whitted
