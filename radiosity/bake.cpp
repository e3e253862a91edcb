#include "radiosity/bake.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "mesh/errors.h"
#include "radiosity/checkpoint.h"
#include "radiosity/contrast.h"
#include "radiosity/specular_geometry.h"

namespace radbake::radiosity {
namespace {

/// Passes a library's progress on under the bake's own phase name.
ProgressFn renamed(const ProgressFn& progress, std::string_view phase) {
    if (!progress) return {};
    return [progress, phase](std::string_view, std::uint64_t done, std::uint64_t total) {
        progress(phase, done, total);
    };
}

/// Diagonal of the bounding box of every mesh and sphere of the scene, scene units.
float scene_diagonal(const mesh::Scene& scene) {
    Eigen::AlignedBox3f box;
    for (const mesh::TriangleMesh& m : scene.meshes) {
        for (const Point3& p : m.positions) box.extend(p);
    }
    for (const mesh::Sphere& s : scene.spheres) {
        box.extend(s.center - Point3::Constant(s.radius));
        box.extend(s.center + Point3::Constant(s.radius));
    }
    return box.isEmpty() ? 0.0f : box.diagonal().norm();
}

/// Form factors and solve on `patches`: one pass of the flat method, checkpointed as pass
/// `pass` when there is a checkpoint.
RadiositySolution solve_flat(const mesh::Scene& scene, const mesh::PatchMesh& patches,
                             const BakeOptions& options, const ProgressFn& progress,
                             BakeCheckpoint* checkpoint, int pass, BakeStats& stats) {
    if (checkpoint) checkpoint->begin_pass(pass);
    auto phase = std::chrono::steady_clock::now();
    const FormFactors form_factors = compute_form_factors(
        scene, patches, options.form_factors, renamed(progress, "form factors"), checkpoint);
    stats.seconds.form_factors += seconds_since(phase);
    stats.form_factors = form_factors.stats();

    phase = std::chrono::steady_clock::now();
    // Progressive refinement keeps no checkpoint of its own: it restarts after the form factors.
    SolverOptions solver = options.solver;
    const bool keeps_state = checkpoint && solver.method != SolverMethod::progressive;
    if (keeps_state) {
        solver.start = checkpoint->solver_state();
        solver.on_sweep = [checkpoint](int it, std::span<const Rgb> b,
                                       std::span<const ResidualSample> history) {
            checkpoint->sweep(it, b, history);
        };
    }
    RadiositySolution solution = solve(patches, form_factors, solver, renamed(progress, "solve"));
    if (keeps_state) {
        const std::size_t before = std::min<std::size_t>(
            solution.history.size(), static_cast<std::size_t>(solution.iterations));
        checkpoint->solved(solution.iterations, solution.radiosity,
                           std::span(solution.history).first(before));
    }
    stats.seconds.solve += seconds_since(phase);
    // The solver counts against its iteration cap; close the phase at what it took.
    if (progress) {
        const auto sweeps = static_cast<std::uint64_t>(std::max(solution.iterations, 1));
        progress("solve", sweeps, sweeps);
    }
    return solution;
}

/// The flat method: patches of the requested size, the full matrix, one solve. With contrast
/// refinement, a first pass on half the patches (or at the patch size asked for) finds where
/// radiosity changes sharply, those patches are cut finer with the other half of the budget
/// (or as many patches again), and the bake is solved again.
RadiositySolution bake_flat(const mesh::Scene& scene, const BakeOptions& options,
                            const ProgressFn& progress, BakeCheckpoint* checkpoint, Bake& bake) {
    BakeStats& stats = bake.stats;
    if (!(options.contrast >= 0) || !std::isfinite(options.contrast)) {
        throw InputError("contrast must be >= 0, got " + std::to_string(options.contrast));
    }
    mesh::PatchOptions first = options.patches;
    const bool refine = options.contrast > 0;
    std::size_t total = 0;
    // A count is split in halves between the passes; a size is kept by the first pass (it is a
    // bound on every patch), and the second may double the count.
    if (refine && first.max_edge == 0) {
        total = first.target_count > 0 ? first.target_count : mesh::k_default_patch_count;
        first.target_count = std::max<std::size_t>(1, total / 2);
    }
    auto phase = std::chrono::steady_clock::now();
    bake.patches = mesh::make_patches(scene, first, renamed(progress, "patching"));
    stats.seconds.patching = seconds_since(phase);
    if (bake.patches.patches.empty()) {
        throw InputError(scene.source.string() + ": no diffuse surface to bake");
    }
    // The first pass only has to find where radiosity changes: a quarter of the gathering rays
    // does (direct light, where shadows are, comes from the analytic emitter exchange).
    BakeOptions first_options = options;
    if (refine) {
        const int rays = options.form_factors.rays_per_patch > 0
                             ? options.form_factors.rays_per_patch
                             : k_default_rays_per_patch;
        first_options.form_factors.rays_per_patch = std::max(16, rays / 4);
    }
    RadiositySolution solution =
        solve_flat(scene, bake.patches, first_options, progress, checkpoint, 0, stats);
    if (!refine) return solution;

    // The most contrasted patches that the other half of the budget can cut (the count is
    // not linear in the marks, since cuts propagate to neighbours: a bisection over them).
    phase = std::chrono::steady_clock::now();
    const std::size_t limit = total > 0 ? total : 2 * bake.patches.patches.size();
    const ContrastMarks marks = mark_contrast(bake.patches, solution.radiosity, options.contrast);
    const auto refined = [&](std::size_t k) {
        return mesh::refine_patches(scene, bake.patches, marks.bounds(k));
    };
    std::size_t marked = marks.order.size();
    mesh::PatchMesh fine = refined(marked);
    if (fine.patches.size() > limit) {
        std::size_t lo = 0, hi = marked;  // refined(lo) fits, refined(hi) does not
        while (hi - lo > 1) {
            const std::size_t mid = lo + (hi - lo) / 2;
            (refined(mid).patches.size() <= limit ? lo : hi) = mid;
        }
        marked = lo;
        fine = refined(marked);
    }
    stats.contrast.first_pass_patches = bake.patches.patches.size();
    stats.contrast.over_threshold = marks.order.size();
    stats.contrast.marked = marked;
    if (marked == 0 && total > 0) {
        // Nothing to refine: the second pass is a one-pass bake of the whole count.
        fine = mesh::make_patches(scene, options.patches, renamed(progress, "patching"));
    }
    stats.seconds.patching += seconds_since(phase);
    // The second pass always runs with every option as asked (the first had a quarter of the
    // rays), on the refined patches, or on the whole count when nothing was over the threshold.
    bake.patches = std::move(fine);
    return solve_flat(scene, bake.patches, options, progress, checkpoint, 1, stats);
}

/// The hierarchical method: the input faces are the roots; elements, clusters and links are
/// refined as the solution needs. Coplanar regions of untextured faces are first triangulated
/// again from their outlines (mesh/coplanar.h), so a tessellated export costs what its surfaces
/// do; faces longer than 16 minimum element sizes are then cut conformingly
/// (mesh::make_patches), which tessellates diffuse spheres and keeps the element trees shallow.
RadiositySolution bake_hierarchical(const mesh::Scene& scene, const BakeOptions& options,
                                    const ProgressFn& progress, Bake& bake,
                                    std::optional<VertexRadiance>& vertices) {
    BakeStats& stats = bake.stats;
    auto phase = std::chrono::steady_clock::now();
    HierarchicalOptions h = options.hierarchical;
    h.crease_angle = options.crease_angle_degrees;
    if (!(h.min_edge >= 0) || !std::isfinite(h.min_edge)) {
        throw InputError("min_edge must be a length >= 0, got " + std::to_string(h.min_edge));
    }
    if (h.min_edge == 0) h.min_edge = scene_diagonal(scene) / 200.0f;
    mesh::PatchOptions roots;
    roots.max_edge = 16.0f * h.min_edge;
    roots.merge_coplanar = true;
    roots.contacts = options.patches.contacts;
    // Spheres within a quarter of the smallest element of their true surface, which the final
    // gather measures (final_gather.h): their silhouettes and contact shadows follow the sphere.
    roots.sphere_sagitta = 0.25f * h.min_edge;
    const mesh::PatchMesh faces = mesh::make_patches(scene, roots, renamed(progress, "patching"));
    stats.seconds.patching = seconds_since(phase);
    if (faces.patches.empty()) {
        throw InputError(scene.source.string() + ": no diffuse surface to bake");
    }
    phase = std::chrono::steady_clock::now();
    HierarchicalSolution s = solve_hierarchical(scene, faces, h, options.solver, progress);
    stats.seconds.refine = s.stats.refine_seconds;
    stats.seconds.solve = s.stats.solve_seconds;
    stats.seconds.form_factors =
        seconds_since(phase) - s.stats.refine_seconds - s.stats.solve_seconds;
    stats.hierarchy = std::move(s.stats);
    bake.patches = std::move(s.patches);
    vertices = std::move(s.vertices);
    return std::move(s.solution);
}

}  // namespace

BakeMethod parse_bake_method(std::string_view name) {
    if (name == "flat") return BakeMethod::flat;
    if (name == "hierarchical") return BakeMethod::hierarchical;
    throw InputError("unknown bake method \"" + std::string(name) +
                     "\" (want flat or hierarchical)");
}

BakeMethod preferred_method(const mesh::Scene& scene) {
    return scene.sky.present() || !collect_specular_geometry(scene).empty()
               ? BakeMethod::flat
               : BakeMethod::hierarchical;
}

std::string_view solve_name(const BakeStats& stats) {
    if (stats.method == BakeMethod::hierarchical) return "hierarchical: Jacobi sweeps over links";
    return solver_method_name(stats.options.solver.method);
}

std::string_view bake_method_name(BakeMethod method) {
    switch (method) {
        case BakeMethod::flat:
            return "flat";
        case BakeMethod::hierarchical:
            return "hierarchical";
    }
    return "flat";
}

Bake run_bake(const mesh::Scene& scene, const BakeOptions& options, const ProgressFn& progress,
              BakeCheckpoint* checkpoint) {
    using clock = std::chrono::steady_clock;
    if (!(options.crease_angle_degrees >= 0.0f && options.crease_angle_degrees <= 180.0f)) {
        throw InputError("crease angle must be in [0, 180] degrees, got " +
                         std::to_string(options.crease_angle_degrees));
    }
    const auto start = clock::now();
    Bake bake;
    bake.scene_hash = scene.content_hash();
    bake.scene_source = scene.source;
    bake.camera = scene.camera;  // for baked.glb
    for (const mesh::Material& m : scene.materials) bake.material_names.push_back(m.name);
    BakeStats& stats = bake.stats;
    stats.options = options;

    stats.method = options.method;
    std::optional<VertexRadiance> hierarchical_vertices;
    RadiositySolution solution =
        stats.method == BakeMethod::flat
            ? bake_flat(scene, options, progress, checkpoint, bake)
            : bake_hierarchical(scene, options, progress, bake, hierarchical_vertices);

    auto phase = clock::now();
    const std::size_t unknowns = 2 * bake.patches.patches.size();
    bake.indirect.resize(unknowns);
    for (std::size_t u = 0; u < unknowns; ++u) {
        const mesh::Patch& p = bake.patches.patches[u / 2];
        const Rgb emittance = u % 2 == 0 ? p.emittance : Rgb::Zero();
        // Clamp tiny negative values from rounding: indirect light is never negative.
        const Rgb direct = u < solution.direct.size() ? solution.direct[u] : Rgb::Zero();
        bake.indirect[u] = (solution.radiosity[u] - emittance - direct).max(0.0f);
    }
    bake.radiosity = std::move(solution.radiosity);
    if (hierarchical_vertices) {
        bake.vertices = std::move(*hierarchical_vertices);
    } else {
        bake.vertices = compute_vertex_radiance(bake.patches, bake.radiosity, bake.indirect,
                                                options.crease_angle_degrees);
    }
    stats.seconds.vertex_radiance = seconds_since(phase);

    stats.patches = bake.patches.patches.size();
    stats.unknowns = unknowns;
    stats.shading_vertices = bake.vertices.positions.size();
    stats.max_edge = bake.patches.max_edge;
    stats.diffuse_area = bake.patches.total_area();
    stats.repair = bake.patches.repair;
    stats.iterations = solution.iterations;
    stats.final_residual = solution.final_residual;
    stats.converged = solution.converged;
    stats.history = std::move(solution.history);
    stats.energy = solution.energy;
    stats.seconds.total = seconds_since(start);
    return bake;
}

}  // namespace radbake::radiosity
