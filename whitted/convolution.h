#pragma once
// Image convolution as the course notes describe it: a square kernel slides over the image and
// the products of its weights with the pixels under it are summed (correlation: the kernel is not
// flipped). Each channel is filtered on its own. docs/filter.md lists the kernels.
#include <string>
#include <vector>

#include "mesh/image.h"

namespace radbake::whitted {

/// A square kernel of odd side `size`, row-major, row 0 at the top (as the image's rows). The
/// result at pixel (x, y) is the sum over rows j and columns i of
/// weights[j * size + i] * pixel(x + i - r, y + j - r), with r = size / 2.
struct Kernel {
    int size = 1;
    std::vector<double> weights{1.0};

    double weight(int i, int j) const { return weights[static_cast<std::size_t>(j) * size + i]; }
    double sum() const;
};

/// What lies beyond the image's edges: the nearest edge pixel (clamp), black (zero), or the
/// pixels of the opposite edge (wrap, as if the image tiled the plane).
enum class Border { clamp, zero, wrap };

/// A filter: one kernel, or a kernel that factors into one row of taps applied along rows and
/// then along columns (Gaussians, boxes; the same sums as `kernel`, in O(size) per pixel), or the
/// gradient magnitude sqrt(x^2 + y^2) of two kernels x and y (Sobel).
struct Filter {
    enum class Kind { kernel, separable, gradient_magnitude };
    Kind kind = Kind::kernel;
    Kernel kernel;             ///< kernel; separable: the outer product of taps; magnitude: x
    Kernel kernel_y;           ///< gradient_magnitude only
    std::vector<double> taps;  ///< separable only: kernel = taps^T taps
    std::string name = "identity";

    /// The sum of the weights of `kernel` (for gradient magnitudes, of both kernels).
    double sum() const;
};

/// The Sobel kernels of the notes, rows top to bottom. sobel-y, [1,2,1; 0,0,0; -1,-2,-1], is
/// positive where the rows above are brighter than the rows below (y grows downward); sobel-x is
/// its transpose, positive where the columns on the left are brighter.
Kernel sobel_x_kernel();
Kernel sobel_y_kernel();
/// [0,-1,0; -1,5,-1; 0,-1,0]: the identity plus the negated 4-neighbour Laplacian; sums to 1.
Kernel sharpen_kernel();
/// [1,2,1; 2,4,2; 1,2,1] / 16, the binomial approximation of a Gaussian; sums to 1.
Kernel gaussian3_kernel();

/// Taps exp(-i^2 / (2 sigma^2)) for i in [-r, r], r = ceil(3 sigma), divided by their sum.
/// Throws InputError unless 0 < sigma <= 100.
std::vector<double> gaussian_taps(double sigma);

/// A filter by name: sobel-x, sobel-y, sobel, sharpen, gaussian, gaussian:SIGMA, box:N (N odd,
/// 1..1001, weights 1/N^2). Throws InputError naming the spec when it is none of these.
Filter parse_filter(const std::string& spec);

/// A kernel written "a,b,c;d,e,f;g,h,i": rows separated by ';' (top row first), weights by ','.
/// Throws InputError unless it is a square of odd side with finite numbers.
Kernel parse_kernel_matrix(const std::string& text);

/// A filter of one kernel.
Filter kernel_filter(const Kernel& kernel, const std::string& name);

/// `filter` with its weights divided by its sum (taps by theirs, so that the separable kernel
/// sums to 1). Throws InputError when the sum is 0 (edge detectors, Sobel magnitudes).
Filter normalized(const Filter& filter);

/// Parses "clamp", "zero" or "wrap". Throws InputError otherwise.
Border parse_border(const std::string& text);

/// Filters each channel of a linear HDR image, summing in double and storing float. Negative
/// results are kept (an EXR may hold them).
Image filter_image(const Image& image, const Filter& filter, Border border = Border::clamp);

/// Filters each channel of an 8-bit picture on its stored values (0..255, as they are in the
/// file, not decoded from sRGB), summing in double; each result is rounded to the nearest
/// integer (halves away from zero) and clamped to 0..255.
Picture filter_picture(const Picture& picture, const Filter& filter, Border border = Border::clamp);

/// The Sobel gradient magnitude of each channel, clamp border (what `compare --edges` compares).
Image sobel_magnitude(const Image& image);

}  // namespace radbake::whitted
