#include "mesh/image.h"

#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <string>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"

namespace radbake {
namespace {

static_assert(sizeof(Rgb) == 3 * sizeof(float), "Image pixels are packed float triples");

constexpr const char* k_channels[3] = {"R", "G", "B"};

// radbake's own look at an OpenEXR header (openexr.com, "OpenEXR File Layout") before OpenEXR
// reads it: OpenEXR allocates what each attribute's size field declares (a 385-byte file asked
// for 1.6 GB), and the Image below is as large as the data window says. Each attribute must fit
// in the file, and the data window must be non-empty and no larger than the file's bytes can
// hold. Only the first header is read (a multi-part file's first part is the image read).
void check_exr_header(const std::filesystem::path& path) {
    const std::string name = path.string();
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(name + ": cannot open");
    in.seekg(0, std::ios::end);
    const auto file_size = static_cast<std::uint64_t>(in.tellg());
    in.seekg(0);
    char magic[8] = {};
    if (!in.read(magic, 8) || std::memcmp(magic, "\x76\x2f\x31\x01", 4) != 0) {
        throw InputError(name + ": not an OpenEXR file");
    }
    auto read_string = [&](const char* what) {
        std::string s;
        char c = 0;
        while (in.get(c) && c != '\0') {
            if (s.size() == 255) throw InputError(name + ": EXR header: " + what + " too long");
            s += c;
        }
        if (!in) throw InputError(name + ": EXR header is cut short");
        return s;
    };
    auto read_i32 = [&] {
        unsigned char b[4];
        if (!in.read(reinterpret_cast<char*>(b), 4)) {
            throw InputError(name + ": EXR header is cut short");
        }
        return static_cast<std::int32_t>(std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 |
                                         std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24);
    };
    bool have_window = false;
    std::int64_t window[4] = {};
    for (;;) {
        const std::string attribute = read_string("attribute name");
        if (attribute.empty()) break;
        const std::string type = read_string("attribute type");
        const std::int32_t size = read_i32();
        const auto at = static_cast<std::uint64_t>(in.tellg());
        if (size < 0 || static_cast<std::uint64_t>(size) > file_size - at) {
            throw InputError(name + ": EXR header: attribute " + attribute + " declares " +
                             std::to_string(size) + " bytes, more than the file holds");
        }
        if (attribute == "dataWindow" && type == "box2i" && size == 16) {
            for (std::int64_t& v : window) v = read_i32();
            have_window = true;
        } else {
            in.seekg(size, std::ios::cur);
        }
    }
    if (!have_window) throw InputError(name + ": EXR header has no dataWindow");
    const std::int64_t width = window[2] - window[0] + 1, height = window[3] - window[1] + 1;
    // Each pixel's three channels take at least 6 bytes (half floats), and zlib packs at most
    // about 1032 bytes into one (zlib's FAQ): a window beyond that is not in the file.
    const std::uint64_t most_pixels = (file_size * 1032 + 65536) / 6;
    if (width < 1 || height < 1 || static_cast<std::uint64_t>(width) > most_pixels ||
        static_cast<std::uint64_t>(height) > most_pixels ||
        static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) > most_pixels) {
        throw InputError(name + ": EXR data window of " + std::to_string(width) + "x" +
                         std::to_string(height) + " pixels does not fit in its " +
                         std::to_string(file_size) + " bytes");
    }
}

}  // namespace

double srgb_encode(double linear) {
    return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

float srgb_encode(float linear) {
    return static_cast<float>(srgb_encode(static_cast<double>(linear)));
}

float srgb_decode(float encoded) {
    return encoded <= 0.04045f ? encoded / 12.92f : std::pow((encoded + 0.055f) / 1.055f, 2.4f);
}

std::uint8_t srgb_byte(float linear) {
    // NaN-safe: std::clamp passes NaN through, and converting it to an integer is undefined.
    const float c = linear >= 0.0f ? std::min(linear, 1.0f) : 0.0f;
    return static_cast<std::uint8_t>(std::lround(255.0f * srgb_encode(c)));
}

void write_exr(const Image& image, const std::filesystem::path& path, ExrPixels pixels) {
    if (image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
        throw std::invalid_argument("write_exr: image size does not match its pixels");
    }
    const bool half = pixels == ExrPixels::half;
    std::vector<Imath::half> halves;
    if (half) {
        halves.reserve(3 * image.pixels.size());
        for (const Rgb& p : image.pixels)
            for (int c = 0; c < 3; ++c) halves.emplace_back(p[c]);
    }
    write_atomically(path, [&](const std::filesystem::path& temporary) {
        try {
            const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
            Imf::Header header(image.width, image.height);
            header.compression() = Imf::ZIP_COMPRESSION;
            for (const char* name : k_channels) {
                header.channels().insert(name, Imf::Channel(type));
            }
            Imf::FrameBuffer frame;
            // OpenEXR only reads through the slices here; the casts drop const for its API.
            char* base = half ? reinterpret_cast<char*>(halves.data())
                              : reinterpret_cast<char*>(const_cast<Rgb*>(image.pixels.data()));
            const std::size_t component = half ? sizeof(Imath::half) : sizeof(float);
            const std::size_t x_stride = 3 * component;
            const std::size_t y_stride = x_stride * static_cast<std::size_t>(image.width);
            for (int c = 0; c < 3; ++c) {
                frame.insert(k_channels[c],
                             Imf::Slice(type, base + c * component, x_stride, y_stride));
            }
            Imf::OutputFile file(temporary.c_str(), header);
            file.setFrameBuffer(frame);
            file.writePixels(image.height);
        } catch (const InputError&) {
            throw;
        } catch (const std::exception& e) {
            throw InputError(path.string() + ": cannot write EXR (" + e.what() + ")");
        }
    });
}

Image read_exr(const std::filesystem::path& path) {
    if (!std::filesystem::is_regular_file(path)) {
        throw InputError(path.string() + ": no such file");
    }
    check_exr_header(path);
    try {
        Imf::InputFile file(path.c_str());
        const Imath::Box2i window = file.header().dataWindow();
        const int width = window.max.x - window.min.x + 1;
        const int height = window.max.y - window.min.y + 1;
        const Imf::ChannelList& channels = file.header().channels();
        for (const char* name : k_channels) {
            if (!channels.findChannel(name)) {
                throw InputError(path.string() + ": no " + name + " channel (need R, G, B)");
            }
        }
        Image image(width, height);
        // The frame buffer is addressed by data-window coordinates. Slice::Make shifts the base
        // by the window's corner in integer arithmetic: the shifted pointer lies outside the
        // pixels, and computing it with pointer arithmetic is undefined behaviour (UBSan).
        const std::size_t x_stride = sizeof(Rgb);
        const std::size_t y_stride = sizeof(Rgb) * static_cast<std::size_t>(width);
        auto* pixels = reinterpret_cast<char*>(image.pixels.data());
        Imf::FrameBuffer frame;
        for (int c = 0; c < 3; ++c) {
            frame.insert(k_channels[c], Imf::Slice::Make(Imf::FLOAT, pixels + c * sizeof(float),
                                                         window, x_stride, y_stride));
        }
        file.setFrameBuffer(frame);
        file.readPixels(window.min.y, window.max.y);
        return image;
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(path.string() + ": cannot read EXR (" + e.what() + ")");
    }
}

void check_finite(const Image& image, const std::filesystem::path& file) {
    for (std::size_t p = 0; p < image.pixels.size(); ++p) {
        const Rgb& v = image.pixels[p];
        if (v.allFinite()) continue;
        const std::size_t x = p % static_cast<std::size_t>(image.width);
        const std::size_t y = p / static_cast<std::size_t>(image.width);
        throw InputError(file.string() + ": pixel (" + std::to_string(x) + ", " +
                         std::to_string(y) + ") is " + (v.hasNaN() ? "NaN" : "infinite") +
                         " (images must hold finite radiance)");
    }
}

Picture to_srgb(const Image& image, float exposure_ev) {
    Picture picture;
    picture.width = image.width;
    picture.height = image.height;
    picture.rgb.resize(image.pixels.size() * 3);
    const float scale = std::exp2(exposure_ev);
    for (std::size_t p = 0; p < image.pixels.size(); ++p) {
        for (int c = 0; c < 3; ++c) picture.rgb[3 * p + c] = srgb_byte(image.pixels[p][c] * scale);
    }
    return picture;
}

void write_png(const Picture& picture, const std::filesystem::path& path) {
    if (picture.width <= 0 || picture.height <= 0 ||
        picture.rgb.size() != static_cast<std::size_t>(picture.width) * picture.height * 3) {
        throw std::invalid_argument("write_png: picture size does not match its pixels");
    }
    // stbi_write_png ignores the results of fwrite and fclose, so a full disk would leave a
    // truncated PNG: encode into memory and write the bytes here, checking every step.
    std::string bytes;
    const auto append = [](void* context, void* data, int size) {
        static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                                   static_cast<std::size_t>(size));
    };
    if (!stbi_write_png_to_func(append, &bytes, picture.width, picture.height, 3,
                                picture.rgb.data(), picture.width * 3)) {
        throw InputError(path.string() + ": cannot encode PNG");
    }
    write_atomically(path, [&](const std::filesystem::path& temporary) {
        write_file_bytes(temporary, bytes, path);
    });
}

namespace {

// radbake's own walk over a PNG's chunks (PNG specification, section 5) before stb_image reads
// it: stb grows its buffer to what each IDAT chunk's length declares (a 100-byte file made it ask
// for 2 GB) and allocates the image IHDR declares. Every chunk must fit in the file, the file
// must reach IEND, and the image must be no larger than its compressed data can hold.
void check_png_chunks(const std::filesystem::path& path) {
    const std::string name = path.string();
    std::ifstream in(path, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    auto u32 = [&](std::size_t at) {
        const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + at);
        return std::uint32_t(b[0]) << 24 | std::uint32_t(b[1]) << 16 | std::uint32_t(b[2]) << 8 |
               std::uint32_t(b[3]);
    };
    std::uint64_t width = 0, height = 0, compressed = 0;
    std::size_t at = 8;
    for (;;) {
        if (bytes.size() - at < 12) throw InputError(name + ": PNG is cut short (no IEND chunk)");
        const std::uint32_t length = u32(at);
        const std::string type = bytes.substr(at + 4, 4);
        if (length > bytes.size() - at - 12) {
            std::string shown = type;
            for (char& c : shown) {
                if (c < 0x20 || c > 0x7e) c = '?';
            }
            throw InputError(name + ": PNG chunk " + shown + " at byte " + std::to_string(at) +
                             " declares " + std::to_string(length) +
                             " bytes, more than the file holds");
        }
        if (type == "IHDR" && length >= 8) {
            width = u32(at + 8);
            height = u32(at + 12);
        }
        if (type == "IDAT") compressed += length;
        at += 12 + static_cast<std::size_t>(length);
        if (type == "IEND") break;
    }
    // At most 8 pixels per byte (1-bit), and zlib packs at most about 1032 bytes into one.
    if (width * height > 8 * (1032 * compressed + 1024)) {
        throw InputError(name + ": PNG of " + std::to_string(width) + "x" + std::to_string(height) +
                         " pixels does not fit in its " + std::to_string(compressed) +
                         " bytes of image data");
    }
}

}  // namespace

Picture read_png(const std::filesystem::path& path) {
    if (!std::filesystem::is_regular_file(path)) {
        throw InputError(path.string() + ": no such file");
    }
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) throw InputError(path.string() + ": cannot open");
    // stb_image reads JPEG, BMP and more too; only PNG is promised, so check the signature.
    unsigned char signature[8] = {};
    const bool is_png = std::fread(signature, 1, 8, file) == 8 &&
                        std::memcmp(signature, "\x89PNG\r\n\x1a\n", 8) == 0;
    if (!is_png) {
        std::fclose(file);
        throw InputError(path.string() + ": not a PNG file");
    }
    try {
        check_png_chunks(path);
    } catch (const InputError&) {
        std::fclose(file);
        throw;
    }
    std::rewind(file);
    const bool sixteen_bit = is_png && stbi_is_16_bit_from_file(file);
    std::rewind(file);
    int width = 0, height = 0, channels = 0;
    unsigned char* data =
        is_png && !sixteen_bit ? stbi_load_from_file(file, &width, &height, &channels, 3) : nullptr;
    std::fclose(file);
    if (!is_png) throw InputError(path.string() + ": not a PNG file");
    if (sixteen_bit) throw InputError(path.string() + ": 16-bit PNG (only 8-bit is read)");
    if (!data) {
        // stb puts an unknown chunk's four type bytes, whatever they are, into its reason.
        std::string reason = stbi_failure_reason();
        for (char& c : reason) {
            if (c < 0x20 || c > 0x7e) c = '?';
        }
        throw InputError(path.string() + ": cannot read PNG (" + reason + ")");
    }
    Picture picture;
    picture.width = width;
    picture.height = height;
    picture.rgb.assign(data, data + static_cast<std::size_t>(width) * height * 3);
    stbi_image_free(data);
    return picture;
}

}  // namespace radbake
