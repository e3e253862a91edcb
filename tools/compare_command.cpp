#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "tools/cli_support.h"
#include "tools/commands.h"
#include "whitted/compare.h"
#include "whitted/convolution.h"

namespace radbake::tools {
namespace {

struct CompareCommandOptions {
    std::string test_path, reference_path;
    bool json = false;
    std::string heatmap_path, sheet_path;
    double max_relmse = -1;  ///< < 0: no threshold
    float exposure_ev = 0;
    double heatmap_max = 0;
    bool edges = false;  ///< compare Sobel gradient magnitudes instead of radiance
};

void run_compare(const CompareCommandOptions& o, const CommonOptions& common) {
    check_output_file(o.heatmap_path, "--heatmap", "");
    check_output_file(o.sheet_path, "--sheet", "");
    radbake::Image test = radbake::read_exr(o.test_path);
    radbake::Image reference = radbake::read_exr(o.reference_path);
    // A NaN or infinite pixel makes every metric NaN or infinite: say which file and pixel.
    radbake::check_finite(test, o.test_path);
    radbake::check_finite(reference, o.reference_path);
    if (test.width != reference.width || test.height != reference.height) {
        throw InputError(o.test_path + ": image is " + std::to_string(test.width) + "x" +
                         std::to_string(test.height) + ", the reference " + o.reference_path +
                         " is " + std::to_string(reference.width) + "x" +
                         std::to_string(reference.height));
    }
    if (o.edges) {
        test = whitted::sobel_magnitude(test);
        reference = whitted::sobel_magnitude(reference);
    }
    whitted::CompareOptions options;
    options.exposure_ev = o.exposure_ev;
    options.heatmap_max = o.heatmap_max;
    const whitted::ImageMetrics m = whitted::compare_images(test, reference, options);
    if (!o.heatmap_path.empty()) {
        radbake::write_png(whitted::make_heatmap(test, reference, options), o.heatmap_path);
    }
    if (!o.sheet_path.empty()) {
        radbake::write_png(
            whitted::make_sheet(test, reference, m, options, o.test_path, o.reference_path),
            o.sheet_path);
    }
    if (o.json) {
        std::printf("%s\n", whitted::metrics_json(m).c_str());
    } else if (!common.quiet) {
        std::printf(
            "relMSE %.6g  RMSE %.6g  MAE %.6g  SSIM %.6f\n"
            "mean  test (%.6g %.6g %.6g)  reference (%.6g %.6g %.6g)  rel. diff (%+.3f%% %+.3f%% "
            "%+.3f%%)\n",
            m.relmse, m.rmse, m.mae, m.ssim, m.test_mean[0], m.test_mean[1], m.test_mean[2],
            m.reference_mean[0], m.reference_mean[1], m.reference_mean[2],
            100 * m.mean_relative_difference[0], 100 * m.mean_relative_difference[1],
            100 * m.mean_relative_difference[2]);
    }
    if (o.max_relmse >= 0 && !(m.relmse <= o.max_relmse)) {
        std::fprintf(stderr, "radbake compare: relMSE %.6g exceeds --max-relmse %.6g\n", m.relmse,
                     o.max_relmse);
        std::fflush(stdout);
        // Exit code 1 means "compared, and the images differ too much" (2 is bad input).
        std::exit(1);
    }
}

}  // namespace

void add_compare_command(CLI::App& app, const CommonOptions& common) {
    auto options = std::make_shared<CompareCommandOptions>();
    auto* cmd = app.add_subcommand(
        "compare",
        "Compare a test render with a reference: relMSE, RMSE, MAE, per-channel means, SSIM.\n"
        "Exit code 1 when relMSE exceeds --max-relmse, 2 when the sizes differ or a file is bad.");
    cmd->add_option("test", options->test_path, "Test image (OpenEXR)")->required();
    cmd->add_option("reference", options->reference_path, "Reference image (OpenEXR)")->required();
    cmd->add_flag("--json", options->json, "Print the metrics as JSON on stdout");
    cmd->add_option("--heatmap", options->heatmap_path,
                    "Write a false-colour PNG of the per-pixel relative error |x-y|/(|y|+0.01)");
    cmd->add_option("--sheet", options->sheet_path,
                    "Write a PNG of test | reference | heatmap with labels and the metrics");
    cmd->add_option("--max-relmse", options->max_relmse,
                    "Fail (exit code 1) when relMSE is larger than this")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--exposure", options->exposure_ev,
                    "Exposure in EV for the pictures and for SSIM's tone mapping (default 0)");
    cmd->add_option("--heatmap-max", options->heatmap_max,
                    "Relative error at the top of the heatmap's colour bar (0: automatic, the "
                    "99th percentile rounded up)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--edges", options->edges,
                  "Compare the Sobel gradient magnitudes of the two images instead of the images "
                  "(every metric, the heatmap and the sheet): blurred or misplaced edges show up");
    cmd->callback([options, &common] { run_compare(*options, common); });
}

}  // namespace radbake::tools
