#pragma once
// HDR images (linear Rec.709: radiance, textures) and their files; shared by every layer.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "mesh/math.h"

namespace radbake {

struct Image {
    int width = 0;
    int height = 0;
    std::vector<Rgb> pixels;  ///< row-major, row 0 at the top

    Image() = default;
    Image(int w, int h)
        : width(w), height(h), pixels(static_cast<std::size_t>(w) * h, Rgb::Zero()) {}
    Rgb& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
    const Rgb& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

/// 8-bit sRGB picture (heatmaps, sheets, previews): row-major RGB triples.
struct Picture {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgb;
};

/// Pixel type of an OpenEXR file's channels: 32-bit float, or 16-bit half (what engines load as
/// lightmaps; 11 significant bits, largest value 65504).
enum class ExrPixels { float32, half };

/// RGB OpenEXR (float32 unless told), written atomically. Throws InputError if the folder is
/// missing.
void write_exr(const Image& image, const std::filesystem::path& path,
               ExrPixels pixels = ExrPixels::float32);
/// Reads an RGB(A) OpenEXR (any pixel type). Throws InputError naming the file on failure.
Image read_exr(const std::filesystem::path& path);
/// Throws InputError "file: pixel (x, y) is NaN" (or infinite) at the first such pixel.
void check_finite(const Image& image, const std::filesystem::path& file);
/// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
float srgb_encode(float linear);
/// The same curve in double precision (image statistics such as SSIM).
double srgb_encode(double linear);
/// Its inverse, from an encoded value in [0, 1] to linear (8-bit textures are decoded by it).
float srgb_decode(float encoded);
/// 8-bit sRGB encoding of a linear value clamped to [0, 1] (NaN counts as 0): the one tone
/// curve of every PNG, picture and baked vertex colour radbake writes.
std::uint8_t srgb_byte(float linear);

/// Tone maps radiance * 2^exposure_ev, clamps to [0, 1], sRGB-encodes, writes PNG atomically.
Picture to_srgb(const Image& image, float exposure_ev);
/// Writes `picture` as PNG atomically; a failed write (full disk, unwritable folder) throws
/// InputError with the system's reason and leaves no file behind.
void write_png(const Picture& picture, const std::filesystem::path& path);
/// Reads an 8-bit PNG as stored (no sRGB decoding): grey is copied to R, G and B, alpha is
/// dropped. Throws InputError naming the file when it is missing, not a PNG, or 16-bit.
Picture read_png(const std::filesystem::path& path);

}  // namespace radbake
