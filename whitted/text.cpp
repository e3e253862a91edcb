#include "whitted/text.h"

#include <stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace radbake::whitted {
namespace {

// stb_easy_font emits quads of four vertices {x, y, z, rgba} (16 bytes each).
struct FontVertex {
    float x, y, z;
    std::uint8_t rgba[4];
};

}  // namespace

std::array<int, 2> text_size(std::string_view text, int scale) {
    std::string copy(text);
    return {stb_easy_font_width(copy.data()) * scale, stb_easy_font_height(copy.data()) * scale};
}

void fill_rect(Picture& picture, int x0, int y0, int x1, int y1, const Colour8& colour) {
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, picture.width);
    y1 = std::min(y1, picture.height);
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
            const std::size_t i = 3 * (static_cast<std::size_t>(y) * picture.width + x);
            picture.rgb[i + 0] = colour[0];
            picture.rgb[i + 1] = colour[1];
            picture.rgb[i + 2] = colour[2];
        }
    }
}

void draw_text(Picture& picture, int x, int y, std::string_view text, const Colour8& colour,
               int scale) {
    std::string copy(text);
    // About 270 bytes per character (stb_easy_font's own estimate); leave room to spare.
    std::vector<FontVertex> vertices(copy.size() * 32 + 64);
    const int quads = stb_easy_font_print(0.0f, 0.0f, copy.data(), nullptr, vertices.data(),
                                          static_cast<int>(vertices.size() * sizeof(FontVertex)));
    for (int q = 0; q < quads; ++q) {
        const FontVertex* v = &vertices[static_cast<std::size_t>(4 * q)];
        float min_x = v[0].x, max_x = v[0].x, min_y = v[0].y, max_y = v[0].y;
        for (int k = 1; k < 4; ++k) {
            min_x = std::min(min_x, v[k].x);
            max_x = std::max(max_x, v[k].x);
            min_y = std::min(min_y, v[k].y);
            max_y = std::max(max_y, v[k].y);
        }
        fill_rect(picture, x + static_cast<int>(std::lround(min_x)) * scale,
                  y + static_cast<int>(std::lround(min_y)) * scale,
                  x + static_cast<int>(std::lround(max_x)) * scale,
                  y + static_cast<int>(std::lround(max_y)) * scale, colour);
    }
}

}  // namespace radbake::whitted
