// radbake bake: patches, form factors and the radiosity solve for one scene, and its files.
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "mesh/errors.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "tools/commands.h"
#include "tools/progress_bar.h"
#include "tools/view/plots.h"

namespace radbake::tools {
namespace {

struct BakeCommandOptions {
    std::filesystem::path scene;
    std::filesystem::path out = "bake";
    std::optional<double> patch_size;
    std::optional<long long> patches;
    bool remesh = false;
    std::optional<long long> rays_per_patch;
    std::string solver = "gauss-seidel";
    double tolerance = 1e-4;
    double crease_angle = 30;
    std::uint64_t seed = 1;
    std::string specular_paths = "on";
    std::filesystem::path plot;
};

radiosity::BakeOptions to_bake_options(const BakeCommandOptions& o) {
    radiosity::BakeOptions options;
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

void run(const BakeCommandOptions& o, const CommonOptions& common) {
    const radiosity::BakeOptions options = to_bake_options(o);
    std::unique_ptr<tbb::global_control> threads;
    if (common.threads > 0) {
        threads = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(common.threads));
    }
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (!std::filesystem::is_directory(o.out)) {
        throw InputError("-o " + o.out.string() + ": cannot create the output folder");
    }
    if (!o.plot.empty() && o.plot.has_parent_path() &&
        !std::filesystem::is_directory(o.plot.parent_path())) {
        throw InputError("--plot " + o.plot.string() + ": folder " + o.plot.parent_path().string() +
                         " does not exist");
    }
    const mesh::Scene scene = mesh::load_scene(o.scene);
    if (!common.quiet) {
        for (const std::string& w : scene.warnings)
            std::fprintf(stderr, "radbake: warning: %s\n", w.c_str());
    }

    // One bar per phase, each counting its own unit; a phase's line ends when it is done.
    ProgressBar patching(common.quiet, "objects"), gathering(common.quiet, "rows"),
        solving(common.quiet, "sweeps");
    struct Phase {
        ProgressBar* bar;
        ProgressFn draw;
    };
    const std::map<std::string, Phase, std::less<>> phases = {
        {"patching", {&patching, patching.callback()}},
        {"form factors", {&gathering, gathering.callback()}},
        {"solve", {&solving, solving.callback()}}};
    const ProgressFn progress = [&](std::string_view phase, std::uint64_t done,
                                    std::uint64_t total) {
        const auto it = phases.find(phase);
        if (it == phases.end() || !it->second.draw) return;
        it->second.draw(phase, done, total);
        if (done >= total) it->second.bar->finish();
    };
    radiosity::Bake bake = radiosity::run_bake(scene, options, progress);
    bake.camera = scene.camera;  // for baked.glb
    patching.finish();
    gathering.finish();
    solving.finish();

    radiosity::write_bake(bake, o.out);
    if (!o.plot.empty())
        write_residual_plot(bake.stats.history,
                            radiosity::solver_method_name(bake.stats.options.solver.method),
                            o.plot);

    if (!common.quiet) {
        const radiosity::BakeStats& s = bake.stats;
        std::printf(
            "baked %zu patches (edge <= %.4g) of %s: %.3g M rays, %llu nonzeros (%.1f MB), %s "
            "%d iterations to residual %.2g; patching %.2f s, form factors %.2f s, solve %.2f s, "
            "total %.2f s -> %s\n",
            s.patches, double(s.max_edge), o.scene.string().c_str(),
            double(s.form_factors.rays_cast) / 1e6,
            static_cast<unsigned long long>(s.form_factors.nonzeros),
            double(s.form_factors.bytes) / (1024.0 * 1024.0),
            std::string(radiosity::solver_method_name(s.options.solver.method)).c_str(),
            s.iterations, s.final_residual, s.seconds.patching, s.seconds.form_factors,
            s.seconds.solve, s.seconds.total, o.out.string().c_str());
    }
}

}  // namespace

void add_bake_command(CLI::App& app, const CommonOptions& common) {
    auto options = std::make_shared<BakeCommandOptions>();
    auto* cmd = app.add_subcommand(
        "bake",
        "Bake radiosity: cut the diffuse surfaces into patches, compute form factors with Embree\n"
        "and solve B = E + rho F B; writes radiosity.vtp, baked.ply, baked.glb, bake.json and "
        "bake.bin");
    cmd->add_option("scene", options->scene,
                    "Scene file (.json) or model (.obj, .ply, .off, .gltf, .glb)")
        ->required();
    cmd->add_option("-o,--out", options->out, "Output folder, created if missing (default: bake)");
    auto* size =
        cmd->add_option("--patch-size", options->patch_size, "Longest patch edge, in scene units");
    auto* count = cmd->add_option("--patches", options->patches,
                                  "About this many patches in all (default 10000)");
    size->excludes(count);
    cmd->add_flag("--remesh", options->remesh,
                  "Isotropic remeshing (CGAL) to the patch size before cutting");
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
        "to <name>-time.png beside it (needs a display)");
    cmd->callback([options, &common] { run(*options, common); });
}

}  // namespace radbake::tools
