#pragma once
// An independent, deliberately naive reference for image convolution, written from the issue's
// definitions and not from whitted/convolution.cpp: the kernel weights are written out here (the
// Gaussian as one 2D window, not as two passes), and every output pixel is a 4-loop sum over
// rows then columns of the kernel with the border rule applied per sample.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesh/image.h"

namespace radbake_test {

struct ReferenceKernel {
    int size = 0;
    std::vector<double> weights;  ///< row-major, top row first
};

/// A named kernel as the issue defines it: sobel-x, sobel-y, sharpen, gaussian,
/// gaussian:SIGMA, box:N. (sobel is two kernels; see reference_filter.)
inline ReferenceKernel reference_kernel(const std::string& name) {
    if (name == "sobel-y") return {3, {1, 2, 1, 0, 0, 0, -1, -2, -1}};
    if (name == "sobel-x") return {3, {1, 0, -1, 2, 0, -2, 1, 0, -1}};
    if (name == "sharpen") return {3, {0, -1, 0, -1, 5, -1, 0, -1, 0}};
    if (name == "gaussian") {
        return {3,
                {1. / 16, 2. / 16, 1. / 16, 2. / 16, 4. / 16, 2. / 16, 1. / 16, 2. / 16, 1. / 16}};
    }
    if (name.rfind("gaussian:", 0) == 0) {
        const double sigma = std::stod(name.substr(9));
        const int r = static_cast<int>(std::ceil(3 * sigma));
        ReferenceKernel k{2 * r + 1, {}};
        double total = 0;
        for (int y = -r; y <= r; ++y) {
            for (int x = -r; x <= r; ++x) {
                k.weights.push_back(std::exp(-(x * x + y * y) / (2 * sigma * sigma)));
                total += k.weights.back();
            }
        }
        for (double& w : k.weights) w /= total;
        return k;
    }
    if (name.rfind("box:", 0) == 0) {
        const int n = std::stoi(name.substr(4));
        return {n, std::vector<double>(n * n, 1.0 / (n * n))};
    }
    throw std::invalid_argument("reference_kernel: " + name);
}

/// Pixel (x, y) of a w x h plane under the border rule "clamp", "zero" or "wrap".
inline double reference_sample(const std::vector<double>& plane, int w, int h, int x, int y,
                               const std::string& border) {
    if (x < 0 || x >= w || y < 0 || y >= h) {
        if (border == "zero") return 0.0;
        if (border == "clamp") {
            x = x < 0 ? 0 : (x >= w ? w - 1 : x);
            y = y < 0 ? 0 : (y >= h ? h - 1 : y);
        } else {
            while (x < 0) x += w;
            while (y < 0) y += h;
            x %= w;
            y %= h;
        }
    }
    return plane[y * w + x];
}

/// The correlation of a plane with a kernel: sum over kernel rows j, then columns i.
inline std::vector<double> reference_correlate(const std::vector<double>& plane, int w, int h,
                                               const ReferenceKernel& k,
                                               const std::string& border) {
    std::vector<double> out(plane.size());
    const int r = k.size / 2;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            double sum = 0;
            for (int j = 0; j < k.size; ++j) {
                for (int i = 0; i < k.size; ++i) {
                    sum += k.weights[j * k.size + i] *
                           reference_sample(plane, w, h, x + i - r, y + j - r, border);
                }
            }
            out[y * w + x] = sum;
        }
    }
    return out;
}

/// A named kernel ("sobel" is sqrt(x^2 + y^2)) or, when `matrix` has weights, that matrix;
/// `normalize` divides the weights by their sum.
inline std::vector<double> reference_filter(const std::vector<double>& plane, int w, int h,
                                            const std::string& name, const std::string& border,
                                            const ReferenceKernel& matrix = {},
                                            bool normalize = false) {
    if (name == "sobel") {
        const auto gx = reference_correlate(plane, w, h, reference_kernel("sobel-x"), border);
        const auto gy = reference_correlate(plane, w, h, reference_kernel("sobel-y"), border);
        std::vector<double> out(plane.size());
        for (std::size_t p = 0; p < out.size(); ++p)
            out[p] = std::sqrt(gx[p] * gx[p] + gy[p] * gy[p]);
        return out;
    }
    ReferenceKernel k = matrix.size > 0 ? matrix : reference_kernel(name);
    if (normalize) {
        double total = 0;
        for (double w8 : k.weights) total += w8;
        for (double& w8 : k.weights) w8 /= total;
    }
    return reference_correlate(plane, w, h, k, border);
}

/// Channel c of an image as doubles.
inline std::vector<double> channel(const radbake::Image& image, int c) {
    std::vector<double> plane(image.pixels.size());
    for (std::size_t p = 0; p < plane.size(); ++p) plane[p] = image.pixels[p][c];
    return plane;
}

/// Channel c of a picture's stored 8-bit values as doubles.
inline std::vector<double> channel(const radbake::Picture& picture, int c) {
    std::vector<double> plane(picture.rgb.size() / 3);
    for (std::size_t p = 0; p < plane.size(); ++p) plane[p] = picture.rgb[3 * p + c];
    return plane;
}

/// A filtered 8-bit value: nearest integer (halves up, since negatives clamp to 0 anyway),
/// then clamped to 0..255.
inline std::uint8_t reference_store_8bit(double v) {
    if (v <= 0) return 0;
    if (v >= 255) return 255;
    return static_cast<std::uint8_t>(std::floor(v + 0.5));
}

}  // namespace radbake_test
