#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "tools/cli_support.h"
#include "tools/commands.h"
#include "whitted/convolution.h"

namespace radbake::tools {
namespace {

struct FilterCommandOptions {
    std::string input_path, output_path;
    std::string kernel;  ///< a name (--kernel) or empty
    std::string matrix;  ///< "a,b,c;d,e,f;g,h,i" (--matrix) or empty
    std::string border = "clamp";
    bool normalize = false;
};

enum class Format { exr, png };

Format image_format(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".exr") return Format::exr;
    if (ext == ".png") return Format::png;
    throw InputError(path + ": unknown image format '" + ext + "' (use .exr or .png)");
}

/// Runs `parse`, prefixing a library's InputError with the option it came from.
template <typename Parse>
auto with_option(const char* option, const Parse& parse) {
    try {
        return parse();
    } catch (const InputError& e) {
        throw InputError(std::string(option) + ": " + e.what());
    }
}

whitted::Filter make_filter(const FilterCommandOptions& o) {
    whitted::Filter filter =
        o.matrix.empty()
            ? with_option("--kernel", [&] { return whitted::parse_filter(o.kernel); })
            : with_option("--matrix", [&] {
                  return whitted::kernel_filter(whitted::parse_kernel_matrix(o.matrix), "matrix");
              });
    if (o.normalize) {
        filter = with_option("--normalize", [&] { return whitted::normalized(filter); });
    }
    return filter;
}

void run_filter(const FilterCommandOptions& o, const CommonOptions& common) {
    const whitted::Filter filter = make_filter(o);
    const whitted::Border border =
        with_option("--border", [&] { return whitted::parse_border(o.border); });
    const Format in = image_format(o.input_path);
    const Format out = image_format(o.output_path);
    if (in == Format::png && out == Format::exr) {
        throw InputError(o.output_path +
                         ": a PNG input is filtered on its 8-bit values and writes a PNG");
    }
    // A folder, device or FIFO as the output is refused before the input is read or filtered.
    check_output_file(o.output_path, "output", "");
    int width = 0, height = 0;
    if (in == Format::png) {
        const radbake::Picture picture = radbake::read_png(o.input_path);
        width = picture.width;
        height = picture.height;
        radbake::write_png(whitted::filter_picture(picture, filter, border), o.output_path);
    } else {
        const radbake::Image image = radbake::read_exr(o.input_path);
        // A NaN or infinite pixel would spread over its kernel's footprint: say which pixel.
        radbake::check_finite(image, o.input_path);
        width = image.width;
        height = image.height;
        const radbake::Image result = whitted::filter_image(image, filter, border);
        if (out == Format::exr) {
            radbake::write_exr(result, o.output_path);
        } else {
            radbake::write_png(radbake::to_srgb(result, 0.0f), o.output_path);
        }
    }
    if (!common.quiet) {
        std::printf("%s (%d x %d): %s, %dx%d, sum %.6g, border %s -> %s\n", o.input_path.c_str(),
                    width, height, filter.name.c_str(), filter.kernel.size, filter.kernel.size,
                    filter.sum(), o.border.c_str(), o.output_path.c_str());
    }
}

}  // namespace

void add_filter_command(CLI::App& app, const CommonOptions& common) {
    auto options = std::make_shared<FilterCommandOptions>();
    auto* cmd = app.add_subcommand(
        "filter",
        "Convolve an image with a kernel (correlation: the kernel is not flipped), per channel.\n"
        "EXR is filtered as linear floats; PNG on its stored 8-bit values, rounded and clamped\n"
        "to 0..255. An EXR may be written as PNG (tone-mapped as render --png does).\n"
        "Kernels: sobel-x, sobel-y ([1,2,1;0,0,0;-1,-2,-1], rows top to bottom), sobel\n"
        "(sqrt(x^2+y^2)), sharpen ([0,-1,0;-1,5,-1;0,-1,0]), gaussian (3x3 binomial / 16),\n"
        "gaussian:SIGMA (radius ceil(3 sigma)), box:N (N odd). See docs/filter.md.");
    cmd->add_option("input", options->input_path, "Input image (.exr or .png)")->required();
    cmd->add_option("output", options->output_path, "Output image (.exr or .png)")->required();
    auto* kernel = cmd->add_option("--kernel", options->kernel,
                                   "Kernel name: sobel-x, sobel-y, sobel, sharpen, gaussian, "
                                   "gaussian:SIGMA, box:N");
    auto* matrix =
        cmd->add_option("--matrix", options->matrix,
                        "Any odd square kernel, rows top to bottom: \"a,b,c;d,e,f;g,h,i\"");
    kernel->excludes(matrix);
    matrix->excludes(kernel);
    cmd->add_option("--border", options->border,
                    "Pixels beyond the edges: clamp (nearest edge pixel, default), zero, wrap");
    cmd->add_flag("--normalize", options->normalize,
                  "Divide the kernel by the sum of its weights (an error when the sum is 0)");
    cmd->callback([options, &common, kernel, matrix] {
        if (kernel->count() == 0 && matrix->count() == 0) {
            throw InputError("filter: give --kernel NAME or --matrix \"a,b,c;d,e,f;g,h,i\"");
        }
        run_filter(*options, common);
    });
}

}  // namespace radbake::tools
