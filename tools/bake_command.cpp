// radbake bake: patches, form factors and the radiosity solve for one scene, and its files.
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "mesh/errors.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "radiosity/checkpoint.h"
#include "radiosity/lightmap.h"
#include "radiosity/specular_geometry.h"
#include "tools/cli_support.h"
#include "tools/commands.h"
#include "tools/progress_bar.h"
#include "tools/view/display.h"
#include "tools/view/plots.h"

namespace radbake::tools {
namespace {

struct BakeCommandOptions {
    std::filesystem::path scene;
    std::filesystem::path out = "bake";
    std::optional<double> patch_size;
    std::optional<long long> patches;
    bool remesh = false;
    bool no_contacts = false;
    std::optional<double> contrast;
    std::optional<long long> rays_per_patch;
    std::string solver = "gauss-seidel";
    double tolerance = 1e-4;
    double crease_angle = 30;
    std::uint64_t seed = 1;
    std::string specular_paths = "on";
    std::filesystem::path plot;
    std::string method = "auto";
    std::optional<double> error;
    std::optional<double> min_patch_size;
    std::optional<long long> link_samples;
    std::optional<long long> gather_rays;
    std::optional<long long> gather_light_samples;
    double checkpoint_interval = 30;
    bool checkpoint_interval_given = false;  ///< --method auto: checkpoints ask for flat
    bool resume = false;
    bool lightmap = false;
    std::optional<double> texel_size;
    long long lightmap_size = 1024;
    long long padding = 2;
    std::string lightmap_content = "radiance";
};

/// The lightmap options of --lightmap; InputError naming the flag when one is out of range.
radiosity::LightmapOptions to_lightmap_options(const BakeCommandOptions& o) {
    radiosity::LightmapOptions options;
    if (o.texel_size) {
        if (!(*o.texel_size > 0) || !std::isfinite(*o.texel_size))
            throw InputError("--texel-size must be a positive length in scene units, got " +
                             std::to_string(*o.texel_size));
        options.atlas.texel_size = static_cast<float>(*o.texel_size);
    }
    if (o.lightmap_size < 8 || o.lightmap_size > 8192 || o.lightmap_size % 2 != 0)
        throw InputError("--lightmap-size must be even and in [8, 8192], got " +
                         std::to_string(o.lightmap_size));
    options.atlas.page_size = static_cast<int>(o.lightmap_size);
    if (o.padding < 1 || o.padding > 64)
        throw InputError("--padding must be in [1, 64] texels, got " + std::to_string(o.padding));
    options.atlas.padding = static_cast<int>(o.padding);
    try {
        options.content = radiosity::parse_lightmap_content(o.lightmap_content);
    } catch (const InputError& e) {
        throw InputError(std::string("--lightmap-content: ") + e.what());
    }
    return options;
}

bool hierarchical_options_given(const BakeCommandOptions& o) {
    return o.error.has_value() || o.min_patch_size.has_value() || o.link_samples.has_value() ||
           o.gather_rays.has_value() || o.gather_light_samples.has_value();
}

/// Options that only the flat method takes, --resume and checkpoints included.
bool flat_chosen(const BakeCommandOptions& o, bool flat_options_given) {
    return flat_options_given || o.resume || o.checkpoint_interval_given;
}

/// `--method auto` left to the scene: no option of either method was given.
bool method_by_scene(const BakeCommandOptions& o, bool flat_options_given) {
    return o.method == "auto" && !flat_chosen(o, flat_options_given) &&
           !hierarchical_options_given(o);
}

/// A count option's value, or InputError naming the option when it is outside [lo, hi].
int count_in_range(long long value, const char* option, int lo, int hi) {
    if (value < lo || value > hi) {
        throw InputError(std::string(option) + " must be in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], got " + std::to_string(value));
    }
    return static_cast<int>(value);
}

radiosity::BakeOptions to_bake_options(const BakeCommandOptions& o, bool flat_options_given) {
    if (o.method == "hierarchical" && flat_options_given) {
        throw InputError(
            "--patches, --patch-size, --remesh, --rays-per-patch, --solver, --specular-paths and "
            "--contrast belong to --method flat");
    }
    const bool hierarchical_options = hierarchical_options_given(o);
    radiosity::BakeOptions options;
    if (o.method == "auto") {
        // The options given choose; with none, run() asks the scene (preferred_method).
        options.method = hierarchical_options && !flat_chosen(o, flat_options_given)
                             ? radiosity::BakeMethod::hierarchical
                             : radiosity::BakeMethod::flat;
    } else {
        try {
            options.method = radiosity::parse_bake_method(o.method);
        } catch (const InputError&) {
            throw InputError("--method: unknown bake method \"" + o.method +
                             "\" (want auto, flat or hierarchical)");
        }
    }
    if (hierarchical_options && options.method == radiosity::BakeMethod::flat) {
        throw InputError(
            "--error, --min-patch-size, --link-samples, --gather-rays and "
            "--gather-light-samples belong to --method hierarchical");
    }
    if (o.gather_rays) {
        options.hierarchical.gather.rays =
            count_in_range(*o.gather_rays, "--gather-rays", 0, 65536);
    }
    if (o.gather_light_samples) {
        options.hierarchical.gather.light_samples =
            count_in_range(*o.gather_light_samples, "--gather-light-samples", 0, 65536);
    }
    if (o.error) {
        if (!(*o.error > 0) || !std::isfinite(*o.error)) {
            throw InputError("--error must be a positive number, got " + std::to_string(*o.error));
        }
        options.hierarchical.error = static_cast<float>(*o.error);
    }
    if (o.min_patch_size) {
        if (!(*o.min_patch_size > 0) || !std::isfinite(*o.min_patch_size)) {
            throw InputError("--min-patch-size must be a positive length in scene units, got " +
                             std::to_string(*o.min_patch_size));
        }
        options.hierarchical.min_edge = static_cast<float>(*o.min_patch_size);
    }
    if (o.link_samples) {
        options.hierarchical.link_samples =
            count_in_range(*o.link_samples, "--link-samples", 1, 4096);
    }
    options.hierarchical.seed = o.seed;
    if (o.patch_size) {
        if (!(*o.patch_size > 0) || !std::isfinite(*o.patch_size)) {
            throw InputError("--patch-size must be a positive length in scene units, got " +
                             std::to_string(*o.patch_size));
        }
        options.patches.max_edge = static_cast<float>(*o.patch_size);
    }
    if (o.patches) {
        if (*o.patches < 1) {
            throw InputError("--patches must be at least 1, got " + std::to_string(*o.patches));
        }
        options.patches.target_count = static_cast<std::size_t>(*o.patches);
    }
    options.patches.remesh = o.remesh;
    options.patches.contacts.enabled = !o.no_contacts;
    if (o.contrast) {
        if (!(*o.contrast >= 0) || !std::isfinite(*o.contrast)) {
            throw InputError("--contrast must be a number >= 0, got " +
                             std::to_string(*o.contrast));
        }
        options.contrast = static_cast<float>(*o.contrast);
    }
    if (o.rays_per_patch) {
        if (*o.rays_per_patch < 1 || *o.rays_per_patch > (1 << 24)) {
            throw InputError("--rays-per-patch must be in [1, 16777216], got " +
                             std::to_string(*o.rays_per_patch));
        }
        options.form_factors.rays_per_patch = static_cast<int>(*o.rays_per_patch);
    }
    options.form_factors.seed = o.seed;
    if (o.specular_paths != "on" && o.specular_paths != "off") {
        throw InputError("--specular-paths must be on or off, got \"" + o.specular_paths + "\"");
    }
    options.form_factors.specular_paths = o.specular_paths == "on";
    try {
        options.solver.method = radiosity::parse_solver_method(o.solver);
    } catch (const InputError& e) {
        throw InputError(std::string("--solver: ") + e.what());
    }
    if (!(o.tolerance > 0) || !std::isfinite(o.tolerance)) {
        throw InputError("--tolerance must be a positive number, got " +
                         std::to_string(o.tolerance));
    }
    options.solver.tolerance = o.tolerance;
    if (!(o.crease_angle >= 0 && o.crease_angle <= 180)) {
        throw InputError("--crease-angle must be in [0, 180] degrees, got " +
                         std::to_string(o.crease_angle));
    }
    options.crease_angle_degrees = static_cast<float>(o.crease_angle);
    return options;
}

void print_summary(const radiosity::BakeStats& s, const BakeCommandOptions& o) {
    if (s.method == radiosity::BakeMethod::hierarchical) {
        const radiosity::HierarchyStats& h = s.hierarchy;
        std::printf(
            "baked %zu leaves of %zu input faces (hierarchical, error %.3g, min edge %.4g) of %s: "
            "%zu links (%.1f MB), %zu clusters, %d rounds, %.3g M rays, %d sweeps to residual "
            "%.2g; patching %.2f s, refine %.2f s, solve %.2f s, final gather %.2f s (%d passes, "
            "%.3g M rays), total %.2f s -> %s\n",
            h.leaves, h.input_faces, double(h.error), double(h.min_edge), o.scene.string().c_str(),
            h.links.total(), double(h.link_bytes) / (1024.0 * 1024.0), h.clusters,
            int(h.rounds.size()), double(h.link_rays + h.escape_rays) / 1e6, s.iterations,
            s.final_residual, s.seconds.patching, s.seconds.refine, s.seconds.solve,
            h.gather.seconds, h.gather_passes,
            double(h.gather.gather_rays + h.gather.shadow_rays) / 1e6, s.seconds.total,
            o.out.string().c_str());
        return;
    }
    std::printf(
        "baked %zu patches (edge <= %.4g) of %s: %.3g M rays, %llu nonzeros (%.1f MB), %s "
        "%d iterations to residual %.2g; patching %.2f s, form factors %.2f s, solve %.2f s, "
        "total %.2f s -> %s\n",
        s.patches, double(s.max_edge), o.scene.string().c_str(),
        double(s.form_factors.rays_cast) / 1e6,
        static_cast<unsigned long long>(s.form_factors.nonzeros),
        double(s.form_factors.bytes) / (1024.0 * 1024.0),
        std::string(radiosity::solver_method_name(s.options.solver.method)).c_str(), s.iterations,
        s.final_residual, s.seconds.patching, s.seconds.form_factors, s.seconds.solve,
        s.seconds.total, o.out.string().c_str());
}

// Bytes a bake holds per patch at least, from measurements (docs/radiosity.md, "Memory"): peak
// resident memory of baking the Cornell box grows from 10,000 to 40,000 patches by 15.1 kB per
// patch at 576 rays per side and 4.6 kB at 16, about 4,350 bytes + 18.7 bytes per ray. The
// bound takes half of each, so that it stays below what a bake really needs.
constexpr std::uint64_t k_bake_bytes_per_patch = 2000;
constexpr std::uint64_t k_bake_bytes_per_patch_ray = 9;

std::uint64_t bake_bytes(std::uint64_t patches, const radiosity::BakeOptions& options) {
    const int rays = options.form_factors.rays_per_patch > 0 ? options.form_factors.rays_per_patch
                                                             : radiosity::k_default_rays_per_patch;
    const std::uint64_t per_patch =
        k_bake_bytes_per_patch + k_bake_bytes_per_patch_ray * static_cast<std::uint64_t>(rays);
    return patches > UINT64_MAX / per_patch ? UINT64_MAX : patches * per_patch;
}

/// Test-only hook (docs/cli.md, "Testing hooks"): with RADBAKE_TEST_STOP_AT=EVENT[@N] in the
/// environment the bake stops itself (SIGSTOP) at the N-th (default first) bake event named
/// EVENT, so that a test can kill it at a known moment or run a second bake beside it.
radiosity::BakeEventFn test_stop_hook() {
    const char* spec = std::getenv("RADBAKE_TEST_STOP_AT");
    if (spec == nullptr || *spec == '\0') return {};
    std::string name = spec;
    long count = 1;
    if (const auto at = name.rfind('@'); at != std::string::npos) {
        count = std::max(1L, std::strtol(name.c_str() + at + 1, nullptr, 10));
        name.resize(at);
    }
    auto seen = std::make_shared<long>(0);
    return [name, count, seen](std::string_view event) {
        if (event == name && ++*seen == count) std::raise(SIGSTOP);
    };
}

/// "--option value", the value as %g prints it.
std::string option_value(const char* option, double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", value);
    return std::string(option) + " " + text;
}

/// The fewest triangles of longest edge `edge` that cover the scene's diffuse area: none holds
/// more than an equilateral triangle of that edge, sqrt(3)/4 edge^2. Throws InputError
/// "<option>: more than 1e15 <what>" past that.
std::uint64_t fewest_triangles(const mesh::Scene& scene, double edge, const std::string& option,
                               const char* what) {
    const double fewest = mesh::diffuse_area(scene) / (std::sqrt(3.0) / 4.0 * edge * edge);
    if (!(fewest <= 1e15)) throw InputError(option + ": more than 1e15 " + what);
    return static_cast<std::uint64_t>(fewest);
}

std::string bake_plan(std::uint64_t patches) {
    return "a bake of at least " + std::to_string(patches) + " patches";
}

/// Refuses checkpoint options that cannot work, before any work.
void check_checkpoint_options(const BakeCommandOptions& o, const radiosity::BakeOptions& options) {
    if (!(o.checkpoint_interval >= 0) || !std::isfinite(o.checkpoint_interval)) {
        throw InputError("--checkpoint-interval must be a number of seconds >= 0, got " +
                         std::to_string(o.checkpoint_interval));
    }
    if (!o.resume) return;
    if (options.method != radiosity::BakeMethod::flat) {
        throw InputError(
            "--resume works with --method flat only: the hierarchical method writes no "
            "checkpoint");
    }
    if (o.checkpoint_interval == 0) {
        throw InputError("--resume needs checkpoints: --checkpoint-interval 0 turns them off");
    }
}

void run(const BakeCommandOptions& o, const CommonOptions& common, bool flat_options_given,
         bool lightmap_options_given) {
    radiosity::BakeOptions options = to_bake_options(o, flat_options_given);
    // The hierarchical bake grows as it refines: it stops refining when its nodes and links
    // take a quarter of the memory limit (measured: the peak is about 3 times that).
    options.hierarchical.max_bytes = memory_limit_bytes(common) / 4;
    check_checkpoint_options(o, options);
    if (lightmap_options_given && !o.lightmap)
        throw InputError(
            "--texel-size, --lightmap-size, --padding and --lightmap-content belong to "
            "--lightmap");
    const radiosity::LightmapOptions lightmap_options = to_lightmap_options(o);
    std::unique_ptr<tbb::global_control> threads;
    if (common.threads > 0) {
        threads = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(common.threads));
    }
    if (o.patches) {
        check_memory_plan(bake_bytes(*o.patches, options), bake_plan(*o.patches), common);
    }
    check_output_file(o.plot, "--plot", "");
    if (!o.plot.empty() && !display_available()) {
        throw InputError("--plot " + o.plot.string() +
                         " needs an X display (DISPLAY is unset or cannot be opened); run "
                         "`xvfb-run -a radbake bake ...`, or bake without --plot");
    }
    const mesh::Scene scene = mesh::load_scene(o.scene);
    print_warnings(scene);
    if (method_by_scene(o, flat_options_given)) options.method = radiosity::preferred_method(scene);
    // Surfaces of mirror or glass, not materials: a library of materials may hold some unused.
    if (options.method == radiosity::BakeMethod::hierarchical &&
        !radiosity::collect_specular_geometry(scene).empty()) {
        std::fprintf(stderr,
                     "radbake: warning: %s: --method hierarchical treats mirrors and glass as "
                     "occluders only: no light reaches diffuse surfaces through them\n",
                     o.scene.string().c_str());
    }
    if (options.method == radiosity::BakeMethod::hierarchical && scene.sky.present()) {
        std::fprintf(stderr,
                     "radbake: warning: %s: --method hierarchical does not gather the sky: "
                     "surfaces get no sky light (bake with --method flat)\n",
                     o.scene.string().c_str());
    }
    if (o.patch_size) {
        const std::string option = option_value("--patch-size", *o.patch_size);
        const std::uint64_t count = fewest_triangles(scene, *o.patch_size, option, "patches");
        check_memory_plan(bake_bytes(count, options), option + ": " + bake_plan(count), common);
    }
    if (options.method == radiosity::BakeMethod::hierarchical && o.min_patch_size) {
        // Input faces are cut to 16 minimum sizes before refinement starts: at least that many
        // roots, each with its patch, nodes and field (about 512 bytes).
        const std::string option = option_value("--min-patch-size", *o.min_patch_size);
        const std::uint64_t count =
            fewest_triangles(scene, 16.0 * *o.min_patch_size, option, "root elements");
        check_memory_plan(count * 512,
                          option + ": a hierarchical bake of at least " + std::to_string(count) +
                              " root elements",
                          common);
    }
    make_output_folder(o.out, "-o");
    // One bake per folder at a time; then a commit a kill interrupted is finished first and the
    // leftovers of uncommitted bakes are removed.
    const radiosity::BakeFolderLock lock(o.out);
    if (lock.stale_owner()) {
        std::fprintf(stderr,
                     "radbake: warning: %s: taking over the lock of process %ld, which is no "
                     "longer running\n",
                     lock.file().string().c_str(), *lock.stale_owner());
    }
    radiosity::recover_bake_folder(o.out);
    const radiosity::BakeEventFn event = test_stop_hook();
    std::optional<radiosity::BakeCheckpoint> checkpoint;
    if (options.method == radiosity::BakeMethod::flat && o.checkpoint_interval > 0) {
        try {
            checkpoint.emplace(o.out, scene.content_hash(),
                               radiosity::checkpoint_fingerprint(options), o.checkpoint_interval,
                               o.resume, event);
        } catch (const InputError& e) {
            if (!o.resume) throw;
            throw InputError(std::string("--resume: ") + e.what() +
                             "; bake without --resume to start over");
        }
        if (o.resume && !checkpoint->resumed()) {
            std::fprintf(stderr,
                         "radbake: warning: --resume: no checkpoint in %s; baking from the "
                         "start\n",
                         o.out.string().c_str());
        }
    }

    // One bar per phase, each counting its own unit; a phase's line ends when it is done.
    ProgressBar patching(common.quiet, "objects"), gathering(common.quiet, "rows"),
        solving(common.quiet, "sweeps"), refining(common.quiet, "links"),
        sweeping(common.quiet, "sweeps"), final_gathering(common.quiet, "vertices");
    struct Phase {
        ProgressBar* bar;
        ProgressFn draw;
    };
    const std::map<std::string, Phase, std::less<>> phases = {
        {"patching", {&patching, patching.callback()}},
        {"form factors", {&gathering, gathering.callback()}},
        {"solve", {&solving, solving.callback()}},
        {"refine", {&refining, refining.callback()}},
        {"gather", {&sweeping, sweeping.callback()}},
        {"final gather", {&final_gathering, final_gathering.callback()}}};
    const ProgressFn progress = [&](std::string_view phase, std::uint64_t done,
                                    std::uint64_t total) {
        const auto it = phases.find(phase);
        if (it == phases.end() || !it->second.draw) return;
        it->second.draw(phase, done, total);
        if (done >= total) it->second.bar->finish();
    };
    const radiosity::Bake bake =
        radiosity::run_bake(scene, options, progress, checkpoint ? &*checkpoint : nullptr);
    for (ProgressBar* bar :
         {&patching, &gathering, &solving, &refining, &sweeping, &final_gathering})
        bar->finish();

    // The lightmap is made before any file is written, so that a chart that fits no page
    // leaves no bake behind.
    std::optional<radiosity::Lightmap> lightmap;
    if (o.lightmap) {
        try {
            lightmap = radiosity::make_lightmap(bake, lightmap_options);
        } catch (const InputError& e) {
            throw InputError(std::string("--lightmap: ") + e.what());
        }
    }
    radiosity::write_bake(bake, o.out, event);
    if (lightmap) radiosity::write_lightmap(*lightmap, bake, o.out);
    const bool resumed = checkpoint && checkpoint->resumed();
    const std::size_t rows_restored = checkpoint ? checkpoint->rows_restored() : 0;
    const std::size_t rows_total = checkpoint ? checkpoint->rows_total() : 0;
    checkpoint.reset();
    radiosity::BakeCheckpoint::remove(o.out);  // the bake is committed: nothing to resume
    if (!o.plot.empty())
        write_residual_plot(bake.stats.history, radiosity::solve_name(bake.stats), o.plot);

    if (bake.stats.method == radiosity::BakeMethod::hierarchical &&
        bake.stats.hierarchy.memory_limit_reached) {
        std::fprintf(
            stderr,
            "radbake: warning: %s: refinement stopped at a quarter of the memory limit (%.3g GB, "
            "--max-memory): the bake is coarser than --error and --min-patch-size ask\n",
            o.scene.string().c_str(), double(memory_limit_bytes(common)) / 1e9);
    }
    if (!common.quiet) {
        if (resumed) {
            std::printf("resumed from %s/%s: %zu of %zu form-factor rows were done\n",
                        o.out.string().c_str(), radiosity::k_checkpoint_folder_name, rows_restored,
                        rows_total);
        }
        print_summary(bake.stats, o);
    }
    if (lightmap && !common.quiet) {
        const mesh::UvAtlas& a = lightmap->atlas;
        std::printf(
            "lightmap: %zu charts on %d page(s) of %d x %d texels, texel size %.4g, "
            "fill rate %.1f%% -> %s/lightmap-*.exr\n",
            a.charts.size(), a.pages, a.options.page_size, a.options.page_size,
            double(a.options.texel_size), 100.0 * a.fill_rate, o.out.string().c_str());
    }
}

}  // namespace

void add_bake_command(CLI::App& app, const CommonOptions& common) {
    auto options = std::make_shared<BakeCommandOptions>();
    auto* cmd = app.add_subcommand(
        "bake",
        "Bake radiosity: cut the diffuse surfaces into patches, compute form factors with Embree\n"
        "and solve B = E + rho F B; writes radiosity.vtp, baked.ply, baked.glb, bake.json and "
        "bake.bin (and with --lightmap lightmap-N.exr, lightmap-N.png and lightmap.json)");
    cmd->add_option("scene", options->scene,
                    "Scene file (.json) or model (.obj, .ply, .off, .gltf, .glb)")
        ->required();
    cmd->add_option("-o,--out", options->out, "Output folder, created if missing (default: bake)");
    cmd->add_option(
        "--method", options->method,
        "auto (default), flat or hierarchical. hierarchical: adaptive elements and links, then "
        "a final gather at every vertex; mirrors and glass only occlude and the sky is not "
        "gathered. flat: fixed patches, one matrix row per patch side, light through mirrors "
        "and glass and from the sky. auto: hierarchical unless the scene has mirror or glass "
        "surfaces or a sky, else flat; an option of one method (--patches, --error, "
        "--checkpoint-interval, ...) chooses it");
    cmd->add_option("--error", options->error,
                    "Hierarchical: refine links whose estimated error exceeds this times the "
                    "scene's average radiosity (default 0.2); the final gather refines leaves "
                    "whose corners differ by more than a quarter of it");
    cmd->add_option("--min-patch-size", options->min_patch_size,
                    "Hierarchical: elements are not split below this edge, scene units "
                    "(default: scene diagonal / 200)");
    cmd->add_option("--link-samples", options->link_samples,
                    "Hierarchical: shadow rays per link between elements (default 16)");
    cmd->add_option("--gather-rays", options->gather_rays,
                    "Hierarchical: final-gather rays per shading vertex side, which measure each "
                    "vertex's radiance where it is (default 1024; 0: the mean of the leaves "
                    "around it)");
    cmd->add_option("--gather-light-samples", options->gather_light_samples,
                    "Hierarchical: emitter samples (one shadow ray each) per shading vertex side "
                    "in the final gather's direct light (default 256)");
    auto* size =
        cmd->add_option("--patch-size", options->patch_size, "Longest patch edge, in scene units");
    auto* count = cmd->add_option("--patches", options->patches,
                                  "About this many patches in all (default 10000)");
    size->excludes(count);
    cmd->add_flag("--remesh", options->remesh,
                  "Isotropic remeshing (CGAL) to the patch size before cutting");
    cmd->add_flag("--no-contacts", options->no_contacts,
                  "Do not split faces along contact lines nor drop hidden parts");
    cmd->add_option("--contrast", options->contrast,
                    "Flat: after a first solve on half the patches (or at --patch-size), cut the "
                    "patches across whose "
                    "edges radiosity changes by more than this fraction finer with the other "
                    "half, and solve again (default 0.1; 0: one pass)");
    cmd->add_option("--rays-per-patch", options->rays_per_patch,
                    "Form-factor rays per patch side (default 576)");
    cmd->add_option("--solver", options->solver, "jacobi, gauss-seidel (default) or progressive");
    cmd->add_option("--tolerance", options->tolerance,
                    "Relative residual at which the solver stops (default 1e-4)");
    cmd->add_option("--crease-angle", options->crease_angle,
                    "Degrees; smooth shading does not average across sharper edges (default 30)");
    cmd->add_option("--seed", options->seed, "Seed of the form-factor rays (default 1)");
    cmd->add_option("--specular-paths", options->specular_paths,
                    "on (default) or off: form-factor rays continue through mirrors and glass");
    cmd->add_option(
        "--plot", options->plot,
        "Write the solver's residual per iteration to this PNG, and per second of solver time "
        "to <name>-time.png beside it (needs a display: refused before the bake without one)");
    cmd->add_option("--checkpoint-interval", options->checkpoint_interval,
                    "Seconds between checkpoints written to <out>/checkpoint (form-factor rows "
                    "done, solver state; also at the end of each phase), removed when the bake "
                    "is complete; 0: none (default 30; the hierarchical method writes none)");
    cmd->add_flag("--resume", options->resume,
                  "Continue the interrupted bake of the same scene and options from its "
                  "checkpoint in the output folder; the result is the same bake.bin bytes as an "
                  "uninterrupted bake (a checkpoint of another scene or options is refused)");
    cmd->add_flag("--lightmap", options->lightmap,
                  "Also write lightmap atlases (lightmap-N.exr, half-float; lightmap-N.png "
                  "previews; lightmap.json) and put TEXCOORD_1 and the lightmap in baked.glb");
    cmd->add_option("--texel-size", options->texel_size,
                    "Lightmap: scene units per texel (default: the smallest at which every "
                    "chart fits one page)");
    cmd->add_option("--lightmap-size", options->lightmap_size,
                    "Lightmap: texels per side of each page, even (default 1024)");
    cmd->add_option("--padding", options->padding,
                    "Lightmap: gutter texels on every side of each chart (default 2: bilinear "
                    "lookups at mip levels 0 and 1 stay inside the chart)");
    cmd->add_option("--lightmap-content", options->lightmap_content,
                    "Lightmap: radiance (default, W sr^-1 m^-2 leaving the surface) or "
                    "irradiance (W m^-2 arriving at it)");
    cmd->callback([options, &common, cmd] {
        bool flat = false;
        for (const char* name : {"--patch-size", "--patches", "--remesh", "--rays-per-patch",
                                 "--solver", "--specular-paths", "--contrast"})
            flat = flat || cmd->count(name) > 0;
        bool lightmap = false;
        for (const char* name :
             {"--texel-size", "--lightmap-size", "--padding", "--lightmap-content"})
            lightmap = lightmap || cmd->count(name) > 0;
        options->checkpoint_interval_given =
            cmd->count("--checkpoint-interval") > 0 && options->checkpoint_interval > 0;
        run(*options, common, flat, lightmap);
    });
}

}  // namespace radbake::tools
