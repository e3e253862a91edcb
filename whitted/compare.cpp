#include "whitted/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "mesh/errors.h"
#include "whitted/text.h"

namespace radbake::whitted {
namespace {

void check_sizes(const Image& test, const Image& reference) {
    if (test.width != reference.width || test.height != reference.height) {
        throw InputError("image sizes differ: test is " + std::to_string(test.width) + "x" +
                         std::to_string(test.height) + ", reference is " +
                         std::to_string(reference.width) + "x" + std::to_string(reference.height));
    }
    if (test.width <= 0 || test.height <= 0) throw InputError("images are empty");
}

// NaN-safe: std::clamp passes NaN through, and converting it to an integer is undefined.
double clamp01(double v) { return v >= 0.0 ? std::min(v, 1.0) : 0.0; }

// A colour-map value in [0, 1] (already display-encoded) as a byte.
std::uint8_t to_byte(double encoded) {
    return static_cast<std::uint8_t>(std::lround(clamp01(encoded) * 255.0));
}

// Tone-mapped luminance in [0, 1] for SSIM.
std::vector<double> encoded_luminance(const Image& image, float exposure_ev) {
    const double scale = std::exp2(static_cast<double>(exposure_ev));
    std::vector<double> out(image.pixels.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
        const double v = clamp01(scale * static_cast<double>(luminance(image.pixels[i])));
        out[i] = srgb_encode(v);
    }
    return out;
}

// Separable Gaussian filter keeping only the "valid" part (windows fully inside the image),
// as in Wang et al.'s reference implementation. Returns the filtered image and its size.
struct FilteredPlane {
    int width, height;
    std::vector<double> values;
};

FilteredPlane gaussian_valid(const std::vector<double>& in, int width, int height,
                             const std::vector<double>& kernel) {
    const int k = static_cast<int>(kernel.size());
    const int w1 = width - k + 1, h1 = height - k + 1;
    std::vector<double> rows(static_cast<std::size_t>(w1) * height);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < w1; ++x) {
            double s = 0;
            for (int i = 0; i < k; ++i)
                s += kernel[i] * in[static_cast<std::size_t>(y) * width + x + i];
            rows[static_cast<std::size_t>(y) * w1 + x] = s;
        }
    }
    FilteredPlane out{w1, h1, std::vector<double>(static_cast<std::size_t>(w1) * h1)};
    for (int y = 0; y < h1; ++y) {
        for (int x = 0; x < w1; ++x) {
            double s = 0;
            for (int i = 0; i < k; ++i)
                s += kernel[i] * rows[static_cast<std::size_t>(y + i) * w1 + x];
            out.values[static_cast<std::size_t>(y) * w1 + x] = s;
        }
    }
    return out;
}

double ssim(const Image& test, const Image& reference, float exposure_ev) {
    const std::vector<double> a = encoded_luminance(test, exposure_ev);
    const std::vector<double> b = encoded_luminance(reference, exposure_ev);
    // 11-tap Gaussian, sigma 1.5 (Wang et al. 2004), shrunk for images smaller than that.
    const int taps = std::min({11, test.width, test.height});
    std::vector<double> kernel(taps);
    double sum = 0;
    for (int i = 0; i < taps; ++i) {
        const double d = i - 0.5 * (taps - 1);
        kernel[i] = std::exp(-d * d / (2.0 * 1.5 * 1.5));
        sum += kernel[i];
    }
    for (double& w : kernel) w /= sum;
    std::vector<double> aa(a.size()), bb(a.size()), ab(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        aa[i] = a[i] * a[i];
        bb[i] = b[i] * b[i];
        ab[i] = a[i] * b[i];
    }
    const int w = test.width, h = test.height;
    const FilteredPlane mu_a = gaussian_valid(a, w, h, kernel),
                        mu_b = gaussian_valid(b, w, h, kernel);
    const FilteredPlane s_aa = gaussian_valid(aa, w, h, kernel),
                        s_bb = gaussian_valid(bb, w, h, kernel);
    const FilteredPlane s_ab = gaussian_valid(ab, w, h, kernel);
    constexpr double c1 = (0.01 * 1.0) * (0.01 * 1.0), c2 = (0.03 * 1.0) * (0.03 * 1.0);
    double total = 0;
    for (std::size_t i = 0; i < mu_a.values.size(); ++i) {
        const double ma = mu_a.values[i], mb = mu_b.values[i];
        const double va = s_aa.values[i] - ma * ma, vb = s_bb.values[i] - mb * mb;
        const double cov = s_ab.values[i] - ma * mb;
        total +=
            ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
    }
    return total / static_cast<double>(mu_a.values.size());
}

// A viridis-like map from a few of its published control points, interpolated linearly in sRGB.
Colour8 false_colour(double t) {
    static constexpr double k_stops[][3] = {
        {0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530}, {0.207, 0.372, 0.553},
        {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551}, {0.135, 0.659, 0.518}, {0.267, 0.749, 0.441},
        {0.478, 0.821, 0.318}, {0.741, 0.873, 0.150}, {0.993, 0.906, 0.144}};
    constexpr int n = static_cast<int>(std::size(k_stops));
    const double x = clamp01(t) * (n - 1);
    const int i = std::min(static_cast<int>(x), n - 2);
    const double f = x - i;
    Colour8 out;
    for (int c = 0; c < 3; ++c) out[c] = to_byte(k_stops[i][c] * (1 - f) + k_stops[i + 1][c] * f);
    return out;
}

std::string format_number(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.3g", v);
    return buffer;
}

void blit(Picture& dst, const Picture& src, int x0, int y0) {
    for (int y = 0; y < src.height; ++y) {
        const int yy = y0 + y;
        if (yy < 0 || yy >= dst.height) continue;
        for (int x = 0; x < src.width; ++x) {
            const int xx = x0 + x;
            if (xx < 0 || xx >= dst.width) continue;
            for (int c = 0; c < 3; ++c) {
                dst.rgb[3 * (static_cast<std::size_t>(yy) * dst.width + xx) + c] =
                    src.rgb[3 * (static_cast<std::size_t>(y) * src.width + x) + c];
            }
        }
    }
}

Picture blank(int width, int height, const Colour8& colour) {
    Picture p{width, height,
              std::vector<std::uint8_t>(3 * static_cast<std::size_t>(width) * height)};
    fill_rect(p, 0, 0, width, height, colour);
    return p;
}

/// `text` shortened from the front ("...tail") until it is at most `width` pixels wide.
std::string fit_label(const std::string& text, int width, int scale) {
    if (text_size(text, scale)[0] <= width) return text;
    for (std::size_t cut = 1; cut < text.size(); ++cut) {
        const std::string shorter = "..." + text.substr(cut);
        if (text_size(shorter, scale)[0] <= width) return shorter;
    }
    return "";
}

constexpr Colour8 k_background{255, 255, 255};
constexpr Colour8 k_ink{0, 0, 0};

}  // namespace

ImageMetrics compare_images(const Image& test, const Image& reference,
                            const CompareOptions& options) {
    check_sizes(test, reference);
    ImageMetrics m;
    m.width = test.width;
    m.height = test.height;
    double sq = 0, rel = 0, abs_sum = 0;
    std::array<double, 3> sum_t{}, sum_r{};
    for (std::size_t i = 0; i < test.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            const double x = test.pixels[i][c], y = reference.pixels[i][c];
            const double d = x - y;
            sq += d * d;
            rel += d * d / (y * y + k_relative_error_epsilon);
            abs_sum += std::fabs(d);
            sum_t[c] += x;
            sum_r[c] += y;
        }
    }
    const double n = static_cast<double>(test.pixels.size());
    m.rmse = std::sqrt(sq / (3 * n));
    m.relmse = rel / (3 * n);
    m.mae = abs_sum / (3 * n);
    for (int c = 0; c < 3; ++c) {
        m.test_mean[c] = sum_t[c] / n;
        m.reference_mean[c] = sum_r[c] / n;
        const double diff = m.test_mean[c] - m.reference_mean[c];
        m.mean_relative_difference[c] = m.reference_mean[c] != 0 ? diff / m.reference_mean[c]
                                        : diff == 0              ? 0.0
                                                                 : std::copysign(INFINITY, diff);
    }
    m.ssim = ssim(test, reference, options.exposure_ev);
    return m;
}

Image relative_error_map(const Image& test, const Image& reference) {
    check_sizes(test, reference);
    Image out(test.width, test.height);
    for (std::size_t i = 0; i < test.pixels.size(); ++i) {
        double e = 0;
        for (int c = 0; c < 3; ++c) {
            const double y = reference.pixels[i][c];
            e += std::fabs(test.pixels[i][c] - y) / (std::fabs(y) + k_relative_error_epsilon);
        }
        // A NaN pixel (in either image) is as wrong as can be: +inf sorts, NaN does not.
        if (std::isnan(e)) e = INFINITY;
        out.pixels[i] = Rgb::Constant(static_cast<float>(e / 3.0));
    }
    return out;
}

double heatmap_scale(const Image& test, const Image& reference, const CompareOptions& options) {
    if (options.heatmap_max > 0) return options.heatmap_max;
    const Image error = relative_error_map(test, reference);
    std::vector<float> values(error.pixels.size());
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = error.pixels[i][0];
    const std::size_t k = std::min(values.size() - 1, values.size() * 99 / 100);
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    const double p99 = values[k];
    if (!(p99 > 0) || !std::isfinite(p99)) return 1.0;
    const double decade = std::pow(10.0, std::floor(std::log10(p99)));
    for (double step : {1.0, 2.0, 5.0, 10.0}) {
        if (p99 <= step * decade * (1 + 1e-12)) return step * decade;
    }
    return 10 * decade;
}

Picture make_heatmap(const Image& test, const Image& reference, const CompareOptions& options) {
    const Image error = relative_error_map(test, reference);
    const double scale = heatmap_scale(test, reference, options);
    const int w = test.width, h = test.height;
    const int text_scale = h >= 200 ? 2 : 1;
    const int bar_width = std::max(8, w / 16);
    const std::string top = format_number(scale), bottom = "0";
    const int label_width =
        std::max(text_size(top, text_scale)[0], text_size("rel. err", text_scale)[0]);
    const int margin = 4 * text_scale;
    const int total_width = w + margin + bar_width + margin + label_width + margin;
    Picture picture = blank(total_width, h, k_background);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const Colour8 c = false_colour(error.at(x, y)[0] / scale);
            fill_rect(picture, x, y, x + 1, y + 1, c);
        }
    }
    const int bar_x = w + margin;
    for (int y = 0; y < h; ++y) {
        const double t = 1.0 - (y + 0.5) / h;
        fill_rect(picture, bar_x, y, bar_x + bar_width, y + 1, false_colour(t));
    }
    const int label_x = bar_x + bar_width + margin;
    const int line = text_size("0", text_scale)[1];
    draw_text(picture, label_x, 0, top, k_ink, text_scale);
    draw_text(picture, label_x, h / 2 - line, "rel. err", k_ink, text_scale);
    draw_text(picture, label_x, h / 2, "|x-y|/", k_ink, text_scale);
    draw_text(picture, label_x, h / 2 + line, "(|y|+.01)", k_ink, text_scale);
    draw_text(picture, label_x, h - line, bottom, k_ink, text_scale);
    return picture;
}

Picture make_sheet(const Image& test, const Image& reference, const ImageMetrics& metrics,
                   const CompareOptions& options, const std::string& test_label,
                   const std::string& reference_label) {
    const Picture a = to_srgb(test, options.exposure_ev);
    const Picture b = to_srgb(reference, options.exposure_ev);
    const Picture heat = make_heatmap(test, reference, options);
    const int text_scale = test.height >= 200 ? 2 : 1;
    const int line = text_size("0", text_scale)[1] + 2 * text_scale;
    const int gap = 8;
    const int header = line + gap;
    char numbers[512];
    std::snprintf(numbers, sizeof numbers,
                  "relMSE %.4g   RMSE %.4g   MAE %.4g   SSIM %.4f\n"
                  "mean test (%.4g, %.4g, %.4g)   reference (%.4g, %.4g, %.4g)\n"
                  "mean rel. difference (%+.2f%%, %+.2f%%, %+.2f%%)   exposure %+.1f EV",
                  metrics.relmse, metrics.rmse, metrics.mae, metrics.ssim, metrics.test_mean[0],
                  metrics.test_mean[1], metrics.test_mean[2], metrics.reference_mean[0],
                  metrics.reference_mean[1], metrics.reference_mean[2],
                  100 * metrics.mean_relative_difference[0],
                  100 * metrics.mean_relative_difference[1],
                  100 * metrics.mean_relative_difference[2], options.exposure_ev);
    const std::array<int, 2> numbers_size = text_size(numbers, text_scale);
    const int width =
        std::max(gap + a.width + gap + b.width + gap + heat.width + gap, numbers_size[0] + 2 * gap);
    const int height = header + a.height + gap + numbers_size[1] + gap;
    Picture sheet = blank(width, height, k_background);
    int x = gap;
    draw_text(sheet, x, gap / 2, fit_label(test_label, a.width, text_scale), k_ink, text_scale);
    blit(sheet, a, x, header);
    x += a.width + gap;
    draw_text(sheet, x, gap / 2, fit_label(reference_label, b.width, text_scale), k_ink,
              text_scale);
    blit(sheet, b, x, header);
    x += b.width + gap;
    draw_text(sheet, x, gap / 2, "relative error", k_ink, text_scale);
    blit(sheet, heat, x, header);
    draw_text(sheet, gap, header + a.height + gap, numbers, k_ink, text_scale);
    return sheet;
}

std::string metrics_json(const ImageMetrics& m) {
    nlohmann::json j;
    j["width"] = m.width;
    j["height"] = m.height;
    j["rmse"] = m.rmse;
    j["relmse"] = m.relmse;
    j["mae"] = m.mae;
    j["ssim"] = m.ssim;
    j["test_mean"] = m.test_mean;
    j["reference_mean"] = m.reference_mean;
    j["mean_relative_difference"] = m.mean_relative_difference;
    j["relative_error_epsilon"] = k_relative_error_epsilon;
    return j.dump(2);
}

}  // namespace radbake::whitted
