#pragma once
// The image loop both renderers share: the options every image needs, the camera at the asked
// size, and a parallel loop over 16 x 16 tiles whose image does not depend on the threads.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <string_view>
#include <thread>
#include <vector>

#include "mesh/progress.h"
#include "mesh/scene.h"
#include "radiosity/ray_scene.h"
#include "whitted/camera.h"
#include "whitted/film.h"

namespace radbake::whitted {

/// Pixels [x0, x1) x [y0, y1) of one tile.
struct TileRect {
    int x0, y0, x1, y1;
    int width() const { return x1 - x0; }
    int pixels() const { return (x1 - x0) * (y1 - y0); }
};

/// Throws InputError unless there is at least one sample per pixel and neither size is
/// negative (0 keeps the camera's size).
void check_image_options(int samples_per_pixel, int width, int height);

/// The scene's camera with its width and height replaced where `width` or `height` is > 0.
Camera image_camera(const mesh::Camera& record, int width, int height);

/// The image cut into k_size x k_size tiles (the last row and column may be smaller).
class TileGrid {
public:
    static constexpr int k_size = 16;

    TileGrid(int width, int height)
        : m_width(width),
          m_height(height),
          m_tiles_x((width + k_size - 1) / k_size),
          m_tiles_y((height + k_size - 1) / k_size) {}

    int count() const { return m_tiles_x * m_tiles_y; }
    TileRect rect(int tile) const {
        const int x0 = (tile % m_tiles_x) * k_size, y0 = (tile / m_tiles_x) * k_size;
        return {x0, y0, std::min(x0 + k_size, m_width), std::min(y0 + k_size, m_height)};
    }

    /// Tile tasks a render is cut into, at least where its samples allow, so that its progress
    /// moves in small steps.
    static constexpr int k_progress_steps = 256;
    /// Rounds no render needs more of, however small its image.
    static constexpr int k_most_passes = 16;
    /// The rounds `run` should make for progress alone: enough for k_progress_steps tile tasks,
    /// at most k_most_passes and `most` (the caller's own limit). Each round of a tile repeats
    /// the tile's set-up (the path tracer hashes its pixels' scramble seeds again: 16 rounds took
    /// 1.3% of the instructions of a 32 x 32 Cornell render at 256 spp), so a large image takes
    /// one.
    int progress_passes(int most) const {
        return std::clamp((k_progress_steps + count() - 1) / count(), 1,
                          std::clamp(most, 1, k_most_passes));
    }

    /// Takes `spp` samples in every pixel of `film`, in `passes` rounds (progress is reported
    /// to `progress` as `phase`, in pixel samples, from the calling thread: after each tile it
    /// renders itself and after each round). In each round every tile takes the next contiguous
    /// range of sample indices:
    /// `render(scratch, tile, rect, s_begin, s_end, film_tile)` adds those samples of the tile's
    /// pixels to its film tile. A Scratch (ray buffers) is made once per thread and reused for
    /// every tile and pass it runs, so no tile allocates; it must carry nothing from one tile to
    /// the next. Tiles are merged in index order, so the image is the same for any threads.
    template <class Scratch, class Render>
    void run(Film& film, int spp, int passes, std::string_view phase, const ProgressFn& progress,
             Render&& render) const {
        std::vector<FilmTile> film_tiles;
        film_tiles.reserve(static_cast<std::size_t>(count()));
        for (int tile = 0; tile < count(); ++tile) {
            const TileRect r = rect(tile);
            film_tiles.push_back(film.make_tile(r.x0, r.y0, r.x1, r.y1));
        }
        const std::uint64_t pixels = static_cast<std::uint64_t>(m_width) * m_height;
        const std::uint64_t total = pixels * static_cast<std::uint64_t>(spp);
        if (progress) progress(phase, 0, total);
        passes = std::clamp(passes, 1, std::max(1, spp));
        tbb::enumerable_thread_specific<Scratch> scratches;
        const std::thread::id caller = std::this_thread::get_id();
        std::atomic<std::uint64_t> done{0};  // pixel samples of finished tiles
        std::uint64_t reported = 0;          // the last report's; the calling thread's alone
        const auto report = [&](std::uint64_t now) {
            if (!progress || now <= reported) return;
            reported = now;
            progress(phase, now, total);
        };
        for (int pass = 0; pass < passes; ++pass) {
            const int s_begin = static_cast<int>(static_cast<long long>(spp) * pass / passes);
            const int s_end = static_cast<int>(static_cast<long long>(spp) * (pass + 1) / passes);
            tbb::parallel_for(
                tbb::blocked_range<int>(0, count(), 1),
                [&](const tbb::blocked_range<int>& range) {
                    radiosity::prepare_thread_for_rays();
                    Scratch& scratch = scratches.local();
                    for (int tile = range.begin(); tile != range.end(); ++tile) {
                        const TileRect r = rect(tile);
                        render(scratch, tile, r, s_begin, s_end,
                               film_tiles[static_cast<std::size_t>(tile)]);
                        const std::uint64_t samples =
                            static_cast<std::uint64_t>(r.pixels()) * (s_end - s_begin);
                        const std::uint64_t now = done.fetch_add(samples) + samples;
                        if (std::this_thread::get_id() == caller) report(now);
                    }
                },
                tbb::simple_partitioner());
            report(pixels * static_cast<std::uint64_t>(s_end));
        }
        for (const FilmTile& tile : film_tiles) film.merge(tile);
    }

private:
    int m_width, m_height, m_tiles_x, m_tiles_y;
};

}  // namespace radbake::whitted
