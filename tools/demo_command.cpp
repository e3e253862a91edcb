// `radbake demo`: the whole pipeline on one scene (the Cornell box by default) into one folder:
// bake, Whitted render on the bake, path-traced reference, comparison sheet, VTK view, the
// solver's convergence plot and the path tracer's error against time with the Whitted point.
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "tools/cli_support.h"
#include "tools/commands.h"
#include "tools/progress_bar.h"
#include "tools/view/display.h"
#include "tools/view/plots.h"
#include "tools/view/view.h"
#include "whitted/compare.h"
#include "whitted/path_tracer.h"
#include "whitted/whitted_renderer.h"

namespace radbake::tools {
namespace {

struct DemoOptions {
    std::filesystem::path scene = "data/cornell-box/scene.json";
    std::filesystem::path out = "out";
    int size = 256;
    int whitted_spp = 16;
    int reference_spp = 0;  ///< 0: chosen for about reference_seconds
    double reference_seconds = 60.0;
    std::vector<int> path_spp = {4, 16, 64, 256};
};

struct PathPoint {
    int spp;
    double seconds;
    double relmse;
};

/// Time the path tracer needs for `relmse`, by log-log interpolation between measured points
/// (relMSE falls about as 1 / time); extrapolated from the nearest pair outside their range.
double path_time_for(const std::vector<PathPoint>& points, double relmse) {
    if (points.size() < 2) return NAN;
    std::size_t i = 0;
    while (i + 2 < points.size() && points[i + 1].relmse > relmse) ++i;
    const PathPoint& a = points[i];
    const PathPoint& b = points[i + 1];
    const double slope = std::log(b.seconds / a.seconds) / std::log(b.relmse / a.relmse);
    return a.seconds * std::exp(slope * std::log(relmse / a.relmse));
}

void run_demo(const DemoOptions& o, const CommonOptions& common) {
    std::optional<tbb::global_control> threads;
    if (common.threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism,
                        static_cast<std::size_t>(common.threads));
    }
    if (o.size < 8) throw InputError("--size must be at least 8");
    if (o.whitted_spp < 1) throw InputError("--whitted-spp must be at least 1");
    if (o.reference_spp < 0) throw InputError("--reference-spp must be 0 or more");
    if (!(o.reference_seconds > 0)) throw InputError("--reference-seconds must be positive");
    std::filesystem::create_directories(o.out);
    const std::filesystem::path bake_dir = o.out / "bake";
    std::filesystem::create_directories(bake_dir);
    auto say = [&](const char* text) {
        if (common.quiet) return;
        std::printf("%s\n", text);
        std::fflush(stdout);
    };
    char line[512];

    mesh::LoadOptions load;
    load.width = o.size;
    load.height = o.size;
    const mesh::Scene scene = mesh::load_scene(o.scene, load);
    print_warnings(scene);

    // 1. Bake with default options.
    say("baking (default options) ...");
    radiosity::Bake bake;
    {
        ProgressBar bar(common.quiet, "units");
        // The defaults of `radbake bake`: the method the scene favours (--method auto).
        radiosity::BakeOptions options;
        options.method = radiosity::preferred_method(scene);
        options.hierarchical.max_bytes = memory_limit_bytes(common) / 4;
        bake = radiosity::run_bake(scene, options, bar.callback());
    }
    bake.scene_source = o.scene;
    {
        const radiosity::BakeFolderLock lock(bake_dir);
        radiosity::recover_bake_folder(bake_dir);
        radiosity::write_bake(bake, bake_dir);
    }

    // 2. Whitted renders on the bake: baked, and direct light at render time + baked indirect.
    const whitted::WhittedRenderer whitted_renderer(scene, bake);
    struct WhittedRun {
        whitted::GiMode gi;
        const char* name;
        const char* file;
        whitted::WhittedResult result;
    };
    std::vector<WhittedRun> whitted_runs = {
        {whitted::GiMode::baked, "baked", "whitted", {}},
        {whitted::GiMode::direct_baked, "direct+baked", "whitted-direct", {}}};
    for (WhittedRun& run : whitted_runs) {
        std::snprintf(line, sizeof line, "Whitted render (--gi %s, %d spp) ...", run.name,
                      o.whitted_spp);
        say(line);
        whitted::WhittedOptions w;
        w.samples_per_pixel = o.whitted_spp;
        w.gi = run.gi;
        ProgressBar bar(common.quiet, "samples");
        run.result = whitted_renderer.render_with_stats(w, bar.callback());
        bar.finish();
        radbake::write_exr(run.result.image, o.out / (std::string(run.file) + ".exr"));
        radbake::write_png(radbake::to_srgb(run.result.image, 0),
                           o.out / (std::string(run.file) + ".png"));
    }

    // 3. Path-traced reference: spp from a short timing run unless given.
    const whitted::SceneGeometry geometry(scene);
    whitted::RenderOptions pilot;
    pilot.samples_per_pixel = 4;
    pilot.seed = 1000;
    const double pilot_seconds = whitted::path_trace_with_stats(geometry, pilot).stats.seconds;
    int reference_spp = o.reference_spp;
    if (reference_spp == 0) {
        const double per_spp = std::max(pilot_seconds / 4.0, 1e-6);
        const double target = o.reference_seconds / per_spp;
        reference_spp = 64;
        while (reference_spp * 2 <= target && reference_spp < 65536) reference_spp *= 2;
    }
    std::snprintf(line, sizeof line, "path-traced reference (%d spp, about %.0f s) ...",
                  reference_spp, pilot_seconds / 4.0 * reference_spp);
    say(line);
    whitted::RenderOptions reference_options;
    reference_options.samples_per_pixel = reference_spp;
    reference_options.seed = 1;
    whitted::PathTraceResult reference;
    {
        ProgressBar bar(common.quiet, "samples");
        reference = whitted::path_trace_with_stats(geometry, reference_options, bar.callback());
    }
    radbake::write_exr(reference.image, o.out / "reference.exr");
    radbake::write_png(radbake::to_srgb(reference.image, 0), o.out / "reference.png");

    // 4. Comparison sheets and metrics.
    std::vector<whitted::ImageMetrics> whitted_metrics;
    for (const WhittedRun& run : whitted_runs) {
        const whitted::ImageMetrics m = whitted::compare_images(run.result.image, reference.image);
        whitted_metrics.push_back(m);
        radbake::write_png(
            whitted::make_sheet(run.result.image, reference.image, m, {},
                                std::string("Whitted --gi ") + run.name,
                                "path tracer, " + std::to_string(reference_spp) + " spp"),
            o.out / ("compare-" + std::string(run.file) + ".png"));
    }

    // 5. The path tracer's relMSE against time (independent seeds from the reference's).
    std::vector<PathPoint> path_points;
    for (std::size_t i = 0; i < o.path_spp.size(); ++i) {
        const int spp = o.path_spp[i];
        if (spp >= reference_spp) continue;
        std::snprintf(line, sizeof line, "path tracer at %d spp for the error plot ...", spp);
        say(line);
        whitted::RenderOptions p;
        p.samples_per_pixel = spp;
        p.seed = 100 + i;
        const whitted::PathTraceResult r = whitted::path_trace_with_stats(geometry, p);
        path_points.push_back(
            {spp, r.stats.seconds, whitted::compare_images(r.image, reference.image).relmse});
    }

    // 6. Pictures that need an X display: the VTK view of the bake and the plots.
    const bool display = display_available();
    std::vector<std::string> skipped;
    if (display) {
        ViewOptions view;
        view.vtp = bake_dir / "radiosity.vtp";
        view.png = o.out / "view.png";
        view.camera = scene.camera;
        render_view(view);

        write_residual_plot(bake.stats.history, radiosity::solve_name(bake.stats),
                            o.out / "convergence.png");

        PlotSeries path{"path tracer", {}, {}, false};
        for (const PathPoint& p : path_points) {
            path.x.push_back(p.seconds);
            path.y.push_back(p.relmse);
        }
        std::vector<PlotSeries> error_series = {path};
        for (std::size_t i = 0; i < whitted_runs.size(); ++i) {
            error_series.push_back(
                {std::string("Whitted on the bake, --gi ") + whitted_runs[i].name,
                 {whitted_runs[i].result.stats.seconds},
                 {whitted_metrics[i].relmse},
                 true});
        }
        PlotOptions error;
        error.title =
            "relMSE against the " + std::to_string(reference_spp) + "-spp reference vs render time";
        error.x_label = "render time (s)";
        error.y_label = "relMSE";
        error.log_x = error.log_y = true;
        write_plot(error_series, error, o.out / "error-vs-time.png");
    } else {
        skipped = {"view.png", "convergence.png", "convergence-time.png", "error-vs-time.png"};
    }

    if (common.quiet) return;
    const radiosity::BakeStats& b = bake.stats;
    std::printf("\nradbake demo: %s at %dx%d\n", o.scene.string().c_str(), o.size, o.size);
    std::printf("  %-34s %12s %10s %10s\n", "", "time (s)", "relMSE", "SSIM");
    std::snprintf(line, sizeof line, "bake: %zu patches, %d iterations", b.patches, b.iterations);
    std::printf("  %-34s %12.2f %10s %10s\n", line, b.seconds.total, "", "");
    for (std::size_t i = 0; i < whitted_runs.size(); ++i) {
        std::snprintf(line, sizeof line, "Whitted --gi %s, %d spp", whitted_runs[i].name,
                      o.whitted_spp);
        std::printf("  %-34s %12.3f %10.5f %10.4f\n", line, whitted_runs[i].result.stats.seconds,
                    whitted_metrics[i].relmse, whitted_metrics[i].ssim);
    }
    for (const PathPoint& p : path_points) {
        std::snprintf(line, sizeof line, "path tracer, %d spp", p.spp);
        std::printf("  %-34s %12.3f %10.5f %10s\n", line, p.seconds, p.relmse, "");
    }
    std::snprintf(line, sizeof line, "path tracer reference, %d spp", reference_spp);
    std::printf("  %-34s %12.2f %10s %10s\n", line, reference.stats.seconds, "(ref)", "");
    // The reference's own noise: the path tracer's points follow relMSE ~ c (1/spp + 1/spp_ref)
    // (independent seeds); least squares for c gives the reference's share, c / spp_ref.
    double num = 0, den = 0;
    for (const PathPoint& p : path_points) {
        const double a = 1.0 / p.spp + 1.0 / reference_spp;
        num += p.relmse * a;
        den += a * a;
    }
    if (den > 0) {
        std::printf("  every relMSE above includes the reference's own noise, about %.2g\n",
                    num / den / reference_spp);
    }
    for (std::size_t i = 0; i < whitted_runs.size(); ++i) {
        const double t = path_time_for(path_points, whitted_metrics[i].relmse);
        std::printf("  path tracer time for the relMSE of Whitted --gi %s: about %.2f s (%.0fx)\n",
                    whitted_runs[i].name, t, t / whitted_runs[i].result.stats.seconds);
    }
    std::printf("\nfiles in %s:\n", o.out.string().c_str());
    const char* files[][2] = {
        {"bake/", "the bake: radiosity.vtp, baked.ply, baked.glb, bake.json, bake.bin"},
        {"whitted.exr, whitted.png", "Whitted render on the bake (--gi baked)"},
        {"whitted-direct.exr, whitted-direct.png", "Whitted render, --gi direct+baked"},
        {"reference.exr, reference.png", "path-traced reference"},
        {"compare-whitted.png", "sheet: Whitted | reference | relative error"},
        {"compare-whitted-direct.png", "sheet for --gi direct+baked"},
        {"view.png", "VTK view of the bake from the scene camera"},
        {"convergence.png", "radiosity solver residual per iteration"},
        {"convergence-time.png", "radiosity solver residual against solver time"},
        {"error-vs-time.png", "path tracer relMSE vs time, Whitted points marked"}};
    for (const auto& f : files) std::printf("  %-40s %s\n", f[0], f[1]);
    for (const std::string& s : skipped) {
        std::printf("  (not written: %s needs an X display; run under xvfb-run -a)\n", s.c_str());
    }
}

}  // namespace

void add_demo_command(CLI::App& app, const CommonOptions& common) {
    auto options = std::make_shared<DemoOptions>();
    auto* cmd = app.add_subcommand(
        "demo",
        "The whole pipeline on one scene into --out: bake (default options), Whitted render on\n"
        "the bake, path-traced reference, comparison sheets, VTK view, convergence and\n"
        "error-vs-time plots, and a summary table. Pictures need an X display (xvfb-run -a).");
    cmd->add_option("--scene", options->scene, "Scene file (default data/cornell-box/scene.json)");
    cmd->add_option("--out", options->out, "Output folder, created if missing (default out)");
    cmd->add_option("--size", options->size, "Image width and height in pixels (default 256)");
    cmd->add_option("--whitted-spp", options->whitted_spp,
                    "Sub-pixel samples of the Whitted renders (default 16)");
    cmd->add_option("--reference-spp", options->reference_spp,
                    "Samples per pixel of the path-traced reference (default: a power of two "
                    "chosen for about --reference-seconds)");
    cmd->add_option("--reference-seconds", options->reference_seconds,
                    "Time to aim the reference at when --reference-spp is not given (default 60)");
    cmd->add_option("--path-spp", options->path_spp,
                    "Samples per pixel of the path-traced renders of the error plot "
                    "(default 4 16 64 256; those >= the reference's are skipped)");
    cmd->callback([options, &common] { run_demo(*options, common); });
}

}  // namespace radbake::tools
