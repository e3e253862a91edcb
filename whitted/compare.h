#pragma once
// Image comparison: error metrics between a test render and a reference, a false-colour map of
// the per-pixel relative error, and a side-by-side sheet (test | reference | heatmap).
#include <array>
#include <string>

#include "mesh/image.h"

namespace radbake::whitted {

/// The epsilon of relMSE and of the heatmap's relative error, in radiance units
/// (W sr^-1 m^-2): keeps near-black reference pixels from dominating.
inline constexpr double k_relative_error_epsilon = 0.01;

struct CompareOptions {
    /// Exposure (EV) of the tone mapping used for SSIM and for the sheet's pictures.
    float exposure_ev = 0.0f;
    /// Heatmap colour scale: relative error mapped to the top of the bar. 0: automatic (the
    /// 99th percentile of the per-pixel error rounded up to 1, 2 or 5 times a power of ten).
    double heatmap_max = 0.0;
};

struct ImageMetrics {
    double rmse = 0;    ///< sqrt of the mean of (x - y)^2 over pixels and channels
    double relmse = 0;  ///< mean of (x - y)^2 / (y^2 + eps) over pixels and channels
    double mae = 0;     ///< mean of |x - y| over pixels and channels
    std::array<double, 3> test_mean{};       ///< per channel, radiance
    std::array<double, 3> reference_mean{};  ///< per channel, radiance
    /// (test_mean - reference_mean) / reference_mean per channel (0 when both are 0).
    std::array<double, 3> mean_relative_difference{};
    /// SSIM (Wang et al. 2004: 11x11 Gaussian window, sigma 1.5, K1 0.01, K2 0.03, L = 1) of the
    /// sRGB-encoded, clamped luminance of radiance * 2^exposure; mean over the valid windows.
    double ssim = 1;
    int width = 0, height = 0;
};

/// Compares `test` with `reference`. Throws InputError when the sizes differ or are empty.
ImageMetrics compare_images(const Image& test, const Image& reference,
                            const CompareOptions& options = {});

/// Per-pixel relative error |x - y| / (|y| + eps), averaged over the three channels.
Image relative_error_map(const Image& test, const Image& reference);

/// The heatmap scale `options.heatmap_max`, or the automatic one (see CompareOptions).
double heatmap_scale(const Image& test, const Image& reference, const CompareOptions& options);

/// False-colour picture of the relative error map (viridis-like map, 0 at the bottom of the
/// bar), with a colour bar and its scale on the right.
Picture make_heatmap(const Image& test, const Image& reference, const CompareOptions& options = {});

/// test | reference | heatmap side by side, each labelled, with the metrics printed underneath.
/// `test_label` and `reference_label` name the images (file names, integrators).
Picture make_sheet(const Image& test, const Image& reference, const ImageMetrics& metrics,
                   const CompareOptions& options = {}, const std::string& test_label = "test",
                   const std::string& reference_label = "reference");

/// The metrics as a JSON object (keys rmse, relmse, mae, ssim, test_mean, reference_mean,
/// mean_relative_difference, width, height), pretty-printed.
std::string metrics_json(const ImageMetrics& metrics);

}  // namespace radbake::whitted
