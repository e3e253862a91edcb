#include "whitted/convolution.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <numeric>

#include "mesh/errors.h"

namespace radbake::whitted {
namespace {

constexpr double k_max_sigma = 100.0;
constexpr int k_max_box = 1001;

/// One channel of an image, row-major, row 0 at the top.
struct Plane {
    int width = 0;
    int height = 0;
    std::vector<double> values;
};

/// The coordinate that stands in for `i` on an axis of `n` pixels, or -1 for a zero pixel.
int border_index(int i, int n, Border border) {
    if (i >= 0 && i < n) return i;
    switch (border) {
        case Border::clamp:
            return std::clamp(i, 0, n - 1);
        case Border::zero:
            return -1;
        case Border::wrap:
            return ((i % n) + n) % n;
    }
    return -1;
}

/// Runs `row(y)` for every row; rows are independent, so any thread count gives the same bytes.
template <typename RowFunction>
void for_each_row(int height, const RowFunction& row) {
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) row(y);
    });
}

/// The direct sum: rows of the kernel top to bottom, each left to right.
Plane correlate(const Plane& in, const Kernel& kernel, Border border) {
    const int radius = kernel.size / 2;
    Plane out{in.width, in.height, std::vector<double>(in.values.size(), 0.0)};
    for_each_row(in.height, [&](int y) {
        for (int x = 0; x < in.width; ++x) {
            double sum = 0.0;
            for (int j = 0; j < kernel.size; ++j) {
                const int yy = border_index(y + j - radius, in.height, border);
                if (yy < 0) continue;
                for (int i = 0; i < kernel.size; ++i) {
                    const int xx = border_index(x + i - radius, in.width, border);
                    if (xx < 0) continue;
                    sum += kernel.weight(i, j) *
                           in.values[static_cast<std::size_t>(yy) * in.width + xx];
                }
            }
            out.values[static_cast<std::size_t>(y) * in.width + x] = sum;
        }
    });
    return out;
}

/// One pass of a separable filter: along rows (dx = 1) or along columns (dx = 0).
Plane correlate_taps(const Plane& in, const std::vector<double>& taps, bool along_rows,
                     Border border) {
    const int radius = static_cast<int>(taps.size()) / 2;
    Plane out{in.width, in.height, std::vector<double>(in.values.size(), 0.0)};
    for_each_row(in.height, [&](int y) {
        for (int x = 0; x < in.width; ++x) {
            double sum = 0.0;
            for (int k = 0; k < static_cast<int>(taps.size()); ++k) {
                const int xx = along_rows ? border_index(x + k - radius, in.width, border) : x;
                const int yy = along_rows ? y : border_index(y + k - radius, in.height, border);
                if (xx < 0 || yy < 0) continue;
                sum += taps[k] * in.values[static_cast<std::size_t>(yy) * in.width + xx];
            }
            out.values[static_cast<std::size_t>(y) * in.width + x] = sum;
        }
    });
    return out;
}

Plane apply(const Plane& in, const Filter& filter, Border border) {
    switch (filter.kind) {
        case Filter::Kind::kernel:
            return correlate(in, filter.kernel, border);
        case Filter::Kind::separable:
            return correlate_taps(correlate_taps(in, filter.taps, true, border), filter.taps, false,
                                  border);
        case Filter::Kind::gradient_magnitude: {
            Plane gx = correlate(in, filter.kernel, border);
            const Plane gy = correlate(in, filter.kernel_y, border);
            for (std::size_t p = 0; p < gx.values.size(); ++p) {
                gx.values[p] = std::sqrt(gx.values[p] * gx.values[p] + gy.values[p] * gy.values[p]);
            }
            return gx;
        }
    }
    return in;
}

Kernel make_kernel(int size, std::vector<double> weights) {
    Kernel k;
    k.size = size;
    k.weights = std::move(weights);
    return k;
}

Filter separable_filter(std::vector<double> taps, const std::string& name) {
    Filter f;
    f.kind = Filter::Kind::separable;
    f.kernel.size = static_cast<int>(taps.size());
    f.kernel.weights.resize(taps.size() * taps.size());
    for (std::size_t j = 0; j < taps.size(); ++j) {
        for (std::size_t i = 0; i < taps.size(); ++i) {
            f.kernel.weights[j * taps.size() + i] = taps[j] * taps[i];
        }
    }
    f.taps = std::move(taps);
    f.name = name;
    return f;
}

/// `text` as a finite number, or nothing; the whole of `text` must be the number.
bool parse_number(const std::string& text, double& value) {
    if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return false;
    char* end = nullptr;
    errno = 0;
    value = std::strtod(text.c_str(), &end);
    return errno == 0 && end == text.c_str() + text.size() && std::isfinite(value);
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> parts;
    std::size_t begin = 0;
    while (true) {
        const std::size_t end = text.find(separator, begin);
        parts.push_back(text.substr(begin, end == std::string::npos ? end : end - begin));
        if (end == std::string::npos) return parts;
        begin = end + 1;
    }
}

std::string trim(const std::string& s) {
    const auto first = s.find_first_not_of(" \t");
    if (first == std::string::npos) return {};
    return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

}  // namespace

double Kernel::sum() const { return std::accumulate(weights.begin(), weights.end(), 0.0); }

double Filter::sum() const {
    return kind == Kind::gradient_magnitude ? kernel.sum() + kernel_y.sum() : kernel.sum();
}

Kernel sobel_x_kernel() { return make_kernel(3, {1, 0, -1, 2, 0, -2, 1, 0, -1}); }
Kernel sobel_y_kernel() { return make_kernel(3, {1, 2, 1, 0, 0, 0, -1, -2, -1}); }
Kernel sharpen_kernel() { return make_kernel(3, {0, -1, 0, -1, 5, -1, 0, -1, 0}); }
Kernel gaussian3_kernel() {
    Kernel k = make_kernel(3, {1, 2, 1, 2, 4, 2, 1, 2, 1});
    for (double& w : k.weights) w /= 16.0;  // exact: powers of two
    return k;
}

std::vector<double> gaussian_taps(double sigma) {
    if (!(sigma > 0.0 && sigma <= k_max_sigma)) {
        throw InputError("Gaussian sigma must be in (0, 100] pixels");
    }
    const int radius = static_cast<int>(std::ceil(3.0 * sigma));
    std::vector<double> taps(2 * radius + 1);
    for (int i = -radius; i <= radius; ++i) {
        taps[i + radius] = std::exp(-(i * i) / (2.0 * sigma * sigma));
    }
    const double total = std::accumulate(taps.begin(), taps.end(), 0.0);
    for (double& t : taps) t /= total;
    return taps;
}

Filter kernel_filter(const Kernel& kernel, const std::string& name) {
    Filter f;
    f.kernel = kernel;
    f.name = name;
    return f;
}

Filter parse_filter(const std::string& spec) {
    if (spec == "sobel-x") return kernel_filter(sobel_x_kernel(), spec);
    if (spec == "sobel-y") return kernel_filter(sobel_y_kernel(), spec);
    if (spec == "sharpen") return kernel_filter(sharpen_kernel(), spec);
    if (spec == "gaussian") return kernel_filter(gaussian3_kernel(), spec);
    if (spec == "sobel") {
        Filter f;
        f.kind = Filter::Kind::gradient_magnitude;
        f.kernel = sobel_x_kernel();
        f.kernel_y = sobel_y_kernel();
        f.name = spec;
        return f;
    }
    const std::size_t colon = spec.find(':');
    const std::string head = spec.substr(0, colon);
    const std::string argument = colon == std::string::npos ? "" : spec.substr(colon + 1);
    double value = 0.0;
    if (head == "gaussian") {
        if (!parse_number(argument, value)) {
            throw InputError("kernel '" + spec + "': sigma must be a number (gaussian:1.5)");
        }
        try {
            return separable_filter(gaussian_taps(value), spec);
        } catch (const InputError& e) {
            throw InputError("kernel '" + spec + "': " + e.what());
        }
    }
    if (head == "box") {
        if (!parse_number(argument, value) || value != std::floor(value) || value < 1 ||
            value > k_max_box || static_cast<int>(value) % 2 == 0) {
            throw InputError("kernel '" + spec + "': box size must be an odd integer in 1..1001");
        }
        const int n = static_cast<int>(value);
        return separable_filter(std::vector<double>(n, 1.0 / n), spec);
    }
    throw InputError("unknown kernel '" + spec +
                     "' (known: sobel-x, sobel-y, sobel, sharpen, gaussian, gaussian:SIGMA, "
                     "box:N)");
}

Kernel parse_kernel_matrix(const std::string& text) {
    const std::vector<std::string> rows = split(text, ';');
    const int size = static_cast<int>(rows.size());
    if (size % 2 == 0) {
        throw InputError("matrix '" + text + "': needs an odd number of rows, has " +
                         std::to_string(size));
    }
    Kernel k;
    k.size = size;
    k.weights.clear();
    for (int j = 0; j < size; ++j) {
        const std::vector<std::string> cells = split(rows[j], ',');
        if (static_cast<int>(cells.size()) != size) {
            throw InputError("matrix '" + text + "': row " + std::to_string(j + 1) + " has " +
                             std::to_string(cells.size()) + " weights, needs " +
                             std::to_string(size) + " (a square)");
        }
        for (const std::string& cell : cells) {
            double w = 0.0;
            if (!parse_number(trim(cell), w)) {
                throw InputError("matrix '" + text + "': '" + cell + "' is not a number");
            }
            k.weights.push_back(w);
        }
    }
    return k;
}

Filter normalized(const Filter& filter) {
    const double total = filter.sum();
    if (total == 0.0 || filter.kind == Filter::Kind::gradient_magnitude) {
        throw InputError("kernel '" + filter.name +
                         "' sums to 0 and cannot be normalized (edge detectors sum to 0)");
    }
    Filter f = filter;
    if (f.kind == Filter::Kind::separable) {
        const double taps_total = std::accumulate(f.taps.begin(), f.taps.end(), 0.0);
        for (double& t : f.taps) t /= taps_total;
        for (double& w : f.kernel.weights) w /= taps_total * taps_total;
    } else {
        for (double& w : f.kernel.weights) w /= total;
    }
    return f;
}

Border parse_border(const std::string& text) {
    if (text == "clamp") return Border::clamp;
    if (text == "zero") return Border::zero;
    if (text == "wrap") return Border::wrap;
    throw InputError("unknown border '" + text + "' (known: clamp, zero, wrap)");
}

Image filter_image(const Image& image, const Filter& filter, Border border) {
    Image out(image.width, image.height);
    Plane plane{image.width, image.height, std::vector<double>(image.pixels.size())};
    for (int c = 0; c < 3; ++c) {
        for (std::size_t p = 0; p < image.pixels.size(); ++p) plane.values[p] = image.pixels[p][c];
        const Plane result = apply(plane, filter, border);
        for (std::size_t p = 0; p < image.pixels.size(); ++p) {
            out.pixels[p][c] = static_cast<float>(result.values[p]);
        }
    }
    return out;
}

Picture filter_picture(const Picture& picture, const Filter& filter, Border border) {
    Picture out = picture;
    const std::size_t count = static_cast<std::size_t>(picture.width) * picture.height;
    Plane plane{picture.width, picture.height, std::vector<double>(count)};
    for (int c = 0; c < 3; ++c) {
        for (std::size_t p = 0; p < count; ++p) plane.values[p] = picture.rgb[3 * p + c];
        const Plane result = apply(plane, filter, border);
        for (std::size_t p = 0; p < count; ++p) {
            // std::round: halves away from zero. NaN (inf - inf from huge weights) becomes 0.
            const double r = result.values[p];
            const double v = std::isnan(r) ? 0.0 : std::clamp(std::round(r), 0.0, 255.0);
            out.rgb[3 * p + c] = static_cast<std::uint8_t>(v);
        }
    }
    return out;
}

Image sobel_magnitude(const Image& image) {
    return filter_image(image, parse_filter("sobel"), Border::clamp);
}

}  // namespace radbake::whitted
