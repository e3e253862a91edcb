// `radbake render`: parses options, loads the scene and runs the chosen integrator.
#include <tbb/global_control.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "radiosity/lightmap.h"
#include "tools/cli_support.h"
#include "tools/commands.h"
#include "tools/progress_bar.h"
#include "whitted/path_tracer.h"
#include "whitted/whitted_renderer.h"

namespace radbake::tools {
namespace {

enum class Integrator { path, whitted };

struct RenderCommandOptions {
    std::filesystem::path scene;
    Integrator integrator = Integrator::path;
    int spp = 16;
    std::optional<int> width;
    std::optional<int> height;
    std::uint64_t seed = 0;
    std::optional<int> max_depth;
    float exposure_ev = 0.0f;
    std::filesystem::path output;
    std::filesystem::path png;
    whitted::SamplerKind sampler = whitted::SamplerKind::sobol;
    whitted::PixelFilterKind pixel_filter = whitted::PixelFilterKind::box;
    std::optional<mesh::TextureFilter> texture_filter;
    // --integrator whitted only:
    std::filesystem::path bake;
    std::string shading = "smooth";
    std::string gi = "baked";
    std::string fresnel = "exact";
    int light_samples = whitted::WhittedOptions{}.light_samples;
    int gather_samples = whitted::WhittedOptions{}.gather_samples;
};

void write_outputs(const radbake::Image& image, const RenderCommandOptions& options) {
    radbake::write_exr(image, options.output);
    if (!options.png.empty()) {
        radbake::write_png(radbake::to_srgb(image, options.exposure_ev), options.png);
    }
}

// Bytes per pixel a render holds at least: the float RGB image (12), the path tracer's double
// RGB sums (24) beside it, and the 8-bit copy (3) for --png.
constexpr std::uint64_t k_image_bytes_per_pixel = 12;
constexpr std::uint64_t k_path_sums_bytes_per_pixel = 24;
constexpr std::uint64_t k_png_bytes_per_pixel = 3;

// The names of the Whitted renderer's modes, as --shading, --gi and --fresnel take them.
const std::map<std::string, whitted::BakeShading> k_shadings{
    {"smooth", whitted::BakeShading::smooth}, {"flat", whitted::BakeShading::flat}};
const std::map<std::string, whitted::GiMode> k_gi_modes{
    {"baked", whitted::GiMode::baked},
    {"direct+baked", whitted::GiMode::direct_baked},
    {"gather", whitted::GiMode::gather},
    {"lightmap", whitted::GiMode::lightmap}};
const std::map<std::string, whitted::FresnelMode> k_fresnel_modes{
    {"exact", whitted::FresnelMode::exact}, {"schlick", whitted::FresnelMode::schlick}};

// Refuses an image whose pixel count does not fit the renderers' 32-bit pixel index, or whose
// buffers alone exceed --max-memory, before any of them is allocated.
void check_image_plan(int width, int height, const RenderCommandOptions& options,
                      const CommonOptions& common) {
    const std::uint64_t pixels = static_cast<std::uint64_t>(width) * height;
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    std::uint64_t per_pixel = k_image_bytes_per_pixel;
    if (options.integrator == Integrator::path) per_pixel += k_path_sums_bytes_per_pixel;
    if (!options.png.empty()) per_pixel += k_png_bytes_per_pixel;
    check_memory_plan(pixels * per_pixel, "a " + size + " render", common);
    if (pixels > static_cast<std::uint64_t>(INT32_MAX)) {
        throw InputError("--width x --height: " + size + " is " + std::to_string(pixels) +
                         " pixels, more than the limit of 2147483647");
    }
}

/// Loads the scene, tells what load_scene noticed (dropped faces, no emitter; --quiet or not)
/// and checks the image's plan against --max-memory.
mesh::Scene load_for_render(const RenderCommandOptions& options, const CommonOptions& common) {
    mesh::LoadOptions load;
    load.width = options.width;
    load.height = options.height;
    mesh::Scene scene = mesh::load_scene(options.scene, load);
    print_warnings(scene);
    check_image_plan(scene.camera.width, scene.camera.height, options, common);
    return scene;
}

std::string rate(double per_second) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2fM", per_second / 1e6);
    return buf;
}

void run_path(const RenderCommandOptions& options, const CommonOptions& common) {
    if (options.output.empty()) throw InputError("-o: the path tracer needs an output .exr");
    const mesh::Scene scene = load_for_render(options, common);

    whitted::RenderOptions render;
    render.samples_per_pixel = options.spp;
    render.seed = options.seed;
    render.max_depth = options.max_depth.value_or(whitted::k_unlimited_depth);
    render.sampler = options.sampler;
    render.pixel_filter = options.pixel_filter;
    if (options.width) render.width = *options.width;
    if (options.height) render.height = *options.height;
    render.texture_filter = options.texture_filter;

    const whitted::SceneGeometry geometry(scene, options.texture_filter);
    whitted::PathTraceResult result;
    {
        ProgressBar bar(common.quiet, "samples");
        result = whitted::path_trace_with_stats(geometry, render, bar.callback());
    }
    write_outputs(result.image, options);
    if (!common.quiet) {
        const whitted::PathTraceStats& s = result.stats;
        const double rays = static_cast<double>(s.closest_rays + s.shadow_rays);
        std::printf(
            "rendered %dx%d at %d spp in %.2f s: %s samples/s, %s rays/s (%s closest, %s "
            "shadow) -> %s\n",
            result.image.width, result.image.height, options.spp, s.seconds,
            rate(static_cast<double>(s.samples) / s.seconds).c_str(),
            rate(rays / s.seconds).c_str(),
            rate(static_cast<double>(s.closest_rays) / s.seconds).c_str(),
            rate(static_cast<double>(s.shadow_rays) / s.seconds).c_str(),
            options.output.string().c_str());
    }
}

void run_whitted(const RenderCommandOptions& options, const CommonOptions& common) {
    if (options.bake.empty()) throw InputError("--integrator whitted needs --bake DIR");
    if (options.output.empty()) throw InputError("-o: the Whitted renderer needs an output .exr");
    whitted::WhittedOptions render;
    render.shading = k_shadings.at(options.shading);
    render.gi = k_gi_modes.at(options.gi);
    render.fresnel = k_fresnel_modes.at(options.fresnel);
    render.samples_per_pixel = options.spp;
    render.seed = options.seed;
    render.max_depth = options.max_depth.value_or(whitted::WhittedOptions{}.max_depth);
    render.light_samples = options.light_samples;
    render.gather_samples = options.gather_samples;
    render.pixel_filter = options.pixel_filter;
    render.texture_filter = options.texture_filter;
    if (options.width) render.width = *options.width;
    if (options.height) render.height = *options.height;
    const mesh::Scene scene = load_for_render(options, common);
    const radiosity::Bake bake = radiosity::read_bake(options.bake);
    whitted::check_bake_matches(scene, bake, options.bake.string());
    std::optional<radiosity::Lightmap> lightmap;
    if (render.gi == whitted::GiMode::lightmap) {
        lightmap = radiosity::read_lightmap(bake, options.bake);
        render.lightmap = &*lightmap;
    }

    const whitted::WhittedRenderer renderer(scene, bake);
    whitted::WhittedResult result;
    {
        ProgressBar bar(common.quiet, "samples");
        result = renderer.render_with_stats(render, bar.callback());
    }
    write_outputs(result.image, options);
    if (!common.quiet) {
        const whitted::WhittedStats& s = result.stats;
        std::printf(
            "rendered %dx%d at %d spp on the bake (%zu patches, --gi %s) in %.3f s: %s "
            "rays/s (%s closest, %s shadow) -> %s\n",
            result.image.width, result.image.height, options.spp, bake.patches.patches.size(),
            options.gi.c_str(), s.seconds,
            rate(static_cast<double>(s.rays + s.shadow_rays) / s.seconds).c_str(),
            rate(static_cast<double>(s.rays) / s.seconds).c_str(),
            rate(static_cast<double>(s.shadow_rays) / s.seconds).c_str(),
            options.output.string().c_str());
    }
}

}  // namespace

void add_render_command(CLI::App& app, const CommonOptions& common) {
    auto options = std::make_shared<RenderCommandOptions>();
    auto* cmd = app.add_subcommand(
        "render",
        "Render a scene: --integrator path is the reference path tracer (next-event estimation\n"
        "and MIS), writing linear radiance to a float32 EXR and optionally a tone-mapped PNG;\n"
        "--integrator whitted ray traces on a bake (--bake DIR, from `radbake bake`).");
    cmd->add_option(
           "scene", options->scene,
           "Scene file (.json) or a single model (.obj with its MTL, .ply, .off, .gltf, .glb)")
        ->required();
    const std::map<std::string, Integrator> integrators{{"path", Integrator::path},
                                                        {"whitted", Integrator::whitted}};
    cmd->add_option("--integrator", options->integrator,
                    "path: reference path tracer (default); whitted: ray tracer on a bake")
        ->transform(CLI::CheckedTransformer(integrators, CLI::ignore_case));
    cmd->add_option("--spp", options->spp, "Samples (paths) per pixel, at least 1 (default 16)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--width", options->width, "Image width in pixels (default: the scene's)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--height", options->height, "Image height in pixels (default: the scene's)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--seed", options->seed,
                    "Seed of every random number; same seed, same image (default 0)");
    cmd->add_option("--max-depth", options->max_depth,
                    "Most bounces per path: 0 shows emitters only, 1 adds direct light "
                    "(default: unlimited, paths end by Russian roulette after 3 bounces); "
                    "whitted: most mirror and glass bounces per ray (default 10)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--exposure", options->exposure_ev,
                    "Exposure in stops for the PNG: radiance is scaled by 2^EV (default 0)");
    cmd->add_option("-o,--output", options->output, "Output image, float32 RGB OpenEXR (.exr)");
    cmd->add_option("--png", options->png, "Also write a tone-mapped sRGB PNG (.png)");
    const std::map<std::string, whitted::SamplerKind> samplers{
        {"sobol", whitted::SamplerKind::sobol}, {"independent", whitted::SamplerKind::independent}};
    cmd->add_option("--sampler", options->sampler,
                    "sobol: Owen-scrambled Sobol' pairs (default); independent: uniform random "
                    "numbers (the baseline for measurements)")
        ->transform(CLI::CheckedTransformer(samplers, CLI::ignore_case));
    const std::map<std::string, whitted::PixelFilterKind> pixel_filters{
        {"box", whitted::PixelFilterKind::box},
        {"tent", whitted::PixelFilterKind::tent},
        {"gaussian", whitted::PixelFilterKind::gaussian},
        {"mitchell", whitted::PixelFilterKind::mitchell}};
    cmd->add_option("--pixel-filter", options->pixel_filter,
                    "How samples make pixels, as Mitsuba 3's rfilters: box (default: each sample "
                    "counts for its own pixel), tent (radius 1), gaussian (sigma 0.5, radius 2) or "
                    "mitchell (B = C = 1/3, radius 2)")
        ->transform(CLI::CheckedTransformer(pixel_filters, CLI::ignore_case));
    const std::map<std::string, mesh::TextureFilter> texture_filters{
        {"nearest", mesh::TextureFilter::nearest},
        {"bilinear", mesh::TextureFilter::bilinear},
        {"trilinear", mesh::TextureFilter::trilinear},
        {"anisotropic", mesh::TextureFilter::anisotropic}};
    cmd->add_option("--texture-filter", options->texture_filter,
                    "Filter of every texture, overriding each material's (docs/textures.md): "
                    "nearest, bilinear, trilinear (mip map) or anisotropic (up to 16 trilinear "
                    "taps along the footprint's major axis)")
        ->transform(CLI::CheckedTransformer(texture_filters, CLI::ignore_case));
    cmd->add_option("--bake", options->bake,
                    "whitted: folder written by `radbake bake` for this scene (reads bake.bin)");
    cmd->add_option("--shading", options->shading,
                    "whitted: smooth (interpolated vertex radiance, default) or flat (each "
                    "patch's own radiosity / pi)")
        ->check(CLI::IsMember(k_shadings, CLI::ignore_case));
    cmd->add_option("--gi", options->gi,
                    "whitted: baked (default: all diffuse light from the bake), direct+baked "
                    "(direct light by shadow rays + the bake's indirect part) or gather (direct "
                    "light + one diffuse bounce reading the bake) or lightmap (diffuse light read "
                    "bilinearly from the lightmap of `radbake bake --lightmap`)")
        ->check(CLI::IsMember(k_gi_modes, CLI::ignore_case));
    cmd->add_option("--fresnel", options->fresnel,
                    "whitted: glass weights by the exact dielectric equations (exact, default) or "
                    "Schlick's approximation (schlick)")
        ->check(CLI::IsMember(k_fresnel_modes, CLI::ignore_case));
    cmd->add_option("--light-samples", options->light_samples,
                    "whitted, direct+baked and gather: shadow rays per diffuse hit per sample "
                    "(default 2)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--gather-samples", options->gather_samples,
                    "whitted, gather: diffuse bounce rays per first diffuse hit per sample "
                    "(default 4)")
        ->check(CLI::PositiveNumber);
    cmd->callback([options, &common] {
        check_output_file(options->output, "-o", ".exr");
        check_output_file(options->png, "--png", ".png");
        // Both sizes on the command line: refuse an absurd image before reading the scene.
        if (options->width && options->height) {
            check_image_plan(*options->width, *options->height, *options, common);
        }
        std::optional<tbb::global_control> threads;
        if (common.threads > 0) {
            threads.emplace(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(common.threads));
        }
        switch (options->integrator) {
            case Integrator::path:
                run_path(*options, common);
                break;
            case Integrator::whitted:
                run_whitted(*options, common);
                break;
        }
    });
}

}  // namespace radbake::tools
