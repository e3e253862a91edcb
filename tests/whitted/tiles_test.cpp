#include "whitted/tiles.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "mesh/errors.h"

namespace radbake::whitted {
namespace {

TEST(TileGrid, TakesEverySampleOfEveryPixelOnceAndReportsProgressUpToTheTotal) {
    const int width = 37, height = 21, spp = 7;
    const TileGrid grid(width, height);
    EXPECT_EQ(grid.count(), 3 * 2);
    EXPECT_EQ(grid.rect(5).x1, width);
    EXPECT_EQ(grid.rect(5).y1, height);
    const std::thread::id caller = std::this_thread::get_id();
    for (int passes : {1, 3, 7, 64}) {
        std::vector<std::atomic<int>> taken(static_cast<std::size_t>(width * height * spp));
        std::vector<std::uint64_t> reports;
        Film film(width, height, PixelFilter(PixelFilterKind::box));
        struct Scratch {};
        grid.run<Scratch>(
            film, spp, passes, "test",
            [&](std::string_view phase, std::uint64_t done, std::uint64_t total) {
                // From this thread alone (ProgressFn's contract), never from TBB's workers.
                EXPECT_EQ(std::this_thread::get_id(), caller);
                EXPECT_EQ(phase, "test");
                EXPECT_EQ(total, static_cast<std::uint64_t>(width) * height * spp);
                reports.push_back(done);
            },
            [&](Scratch&, int, const TileRect& r, int s_begin, int s_end, FilmTile& tile) {
                for (int y = r.y0; y < r.y1; ++y) {
                    for (int x = r.x0; x < r.x1; ++x) {
                        for (int s = s_begin; s < s_end; ++s) {
                            ++taken[static_cast<std::size_t>((y * width + x) * spp + s)];
                            tile.add_sample(x, y, Vec2(0.5f, 0.5f), Rgb(float(x), float(y), 1));
                        }
                    }
                }
            });
        for (const std::atomic<int>& t : taken) ASSERT_EQ(t.load(), 1) << "passes " << passes;
        ASSERT_FALSE(reports.empty());
        EXPECT_EQ(reports.front(), 0u);
        EXPECT_EQ(reports.back(), static_cast<std::uint64_t>(width) * height * spp);
        for (std::size_t i = 1; i < reports.size(); ++i) EXPECT_GT(reports[i], reports[i - 1]);
        // Box filter: each pixel is the mean of its samples, here its own coordinates.
        const Image image = film.resolve();
        const Rgb corner = image.pixels[static_cast<std::size_t>(20 * width + 36)];
        EXPECT_EQ(corner[0], 36.0f);
        EXPECT_EQ(corner[1], 20.0f);
        EXPECT_EQ(corner[2], 1.0f);
    }
}

TEST(TileGrid, ProgressPassesGiveEnoughTileTasksAndNoMore) {
    // 256 x 256 is 256 tiles: one pass is k_progress_steps tasks already.
    EXPECT_EQ(TileGrid(256, 256).progress_passes(16), 1);
    EXPECT_EQ(TileGrid(1024, 768).progress_passes(16), 1);
    // 64 x 64 is 16 tiles: 16 passes make 256 tasks.
    EXPECT_EQ(TileGrid(64, 64).progress_passes(16), 16);
    EXPECT_EQ(TileGrid(64, 64).progress_passes(5), 5);
    // 128 x 96 is 48 tiles: 6 passes make 288 >= 256, 5 would make 240.
    EXPECT_EQ(TileGrid(128, 96).progress_passes(16), 6);
    EXPECT_EQ(TileGrid(16, 16).progress_passes(0), 1);
    // One tile would want 256 passes; no render takes more than k_most_passes.
    EXPECT_EQ(TileGrid(16, 16).progress_passes(1000), TileGrid::k_most_passes);
}

TEST(TileGrid, ImageOptionsAndCameraSize) {
    EXPECT_THROW(check_image_options(0, 10, 10), InputError);
    EXPECT_THROW(check_image_options(1, -1, 10), InputError);
    EXPECT_NO_THROW(check_image_options(1, 0, 0));
    mesh::Camera record;
    record.width = 64;
    record.height = 48;
    const Camera sized = image_camera(record, 32, 0);
    EXPECT_EQ(sized.width(), 32);
    EXPECT_EQ(sized.height(), 48);
}

}  // namespace
}  // namespace radbake::whitted
