#pragma once
// Labels on 8-bit pictures (comparison sheets, colour bars), drawn with Sean Barrett's public
// domain stb_easy_font: ASCII only, glyphs of about 6 x 7 font pixels, scaled by an integer.
#include <array>
#include <cstdint>
#include <string_view>

#include "mesh/image.h"

namespace radbake::whitted {

using Colour8 = std::array<std::uint8_t, 3>;

/// Width and height in picture pixels of `text` (may hold '\n') drawn at `scale`.
std::array<int, 2> text_size(std::string_view text, int scale = 1);

/// Draws `text` with its top-left corner at (x, y), clipped to the picture.
void draw_text(Picture& picture, int x, int y, std::string_view text, const Colour8& colour,
               int scale = 1);

/// Fills the rectangle [x0, x1) x [y0, y1), clipped to the picture.
void fill_rect(Picture& picture, int x0, int y0, int x1, int y1, const Colour8& colour);

}  // namespace radbake::whitted
