#pragma once
// Test helper for the view and plot tests: reads a PNG back into 8-bit RGB, row 0 at the top.
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <vector>

namespace radbake::test {

struct Rgb8Image {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgb;  ///< row-major, row 0 at the top

    std::array<int, 3> at(int x, int y) const {
        const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
    /// Rec.709 weights on the 8-bit values: a ranking of brightness, not a physical quantity.
    double brightness(int x, int y) const {
        const auto p = at(x, y);
        return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    }
    std::size_t distinct_colours() const {
        std::set<std::uint32_t> seen;
        for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
            seen.insert(rgb[i] << 16 | rgb[i + 1] << 8 | rgb[i + 2]);
        }
        return seen.size();
    }
};

inline Rgb8Image read_png_rgb(const std::filesystem::path& path) {
    if (!std::filesystem::exists(path)) throw std::runtime_error(path.string() + ": missing");
    vtkNew<vtkPNGReader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    vtkImageData* data = reader->GetOutput();
    int dims[3];
    data->GetDimensions(dims);
    const int components = data->GetNumberOfScalarComponents();
    if (dims[0] <= 0 || dims[1] <= 0 || components < 3) {
        throw std::runtime_error(path.string() + ": not an RGB PNG");
    }
    Rgb8Image image;
    image.width = dims[0];
    image.height = dims[1];
    image.rgb.resize(3 * static_cast<std::size_t>(dims[0]) * dims[1]);
    for (int y = 0; y < dims[1]; ++y) {
        for (int x = 0; x < dims[0]; ++x) {
            // VTK's images start at the bottom row.
            for (int c = 0; c < 3; ++c) {
                const double v = data->GetScalarComponentAsDouble(x, dims[1] - 1 - y, 0, c);
                image.rgb[3 * (static_cast<std::size_t>(y) * dims[0] + x) + c] =
                    static_cast<std::uint8_t>(v);
            }
        }
    }
    return image;
}

}  // namespace radbake::test
