#pragma once
// The radiosity bake: patches -> form factors -> solve -> vertex radiance, and its files.
// Contract shared with the form-factor and renderer code: /work/notes/radiosity_api.md;
// file formats: docs/bake-format.md.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/math.h"
#include "mesh/patches.h"
#include "mesh/progress.h"
#include "mesh/scene.h"
#include "radiosity/bake_folder.h"
#include "radiosity/form_factors.h"
#include "radiosity/hierarchical.h"
#include "radiosity/solvers.h"
#include "radiosity/vertex_radiance.h"

namespace radbake::radiosity {

/// flat: fixed patches and one gathered matrix row per patch side (form_factors.h);
/// hierarchical: adaptive elements, clusters and links, then a final gather at the shading
/// vertices (hierarchical.h, final_gather.h); mirrors and glass only occlude, and
/// docs/radiosity.md gives its measured accuracy.
enum class BakeMethod { flat, hierarchical };

struct BakeOptions {
    BakeMethod method = BakeMethod::flat;
    mesh::PatchOptions patches;      ///< flat method
    FormFactorOptions form_factors;  ///< flat method
    HierarchicalOptions hierarchical;
    SolverOptions solver;
    float crease_angle_degrees = 30;  ///< shading vertices split where normals differ by more
    /// Flat method: contrast refinement threshold (radiosity/contrast.h): a first pass on half
    /// the patches, the most contrasted of those at or above it cut finer within the other
    /// half; 0: one pass on all of them.
    float contrast = 0.1f;
};

/// Wall time of each phase of run_bake, seconds.
struct PhaseSeconds {
    double patching = 0;
    double refine = 0;  ///< hierarchical: link refinement (its rays included)
    double form_factors = 0;
    double solve = 0;
    double vertex_radiance = 0;  ///< the final gather included
    double total = 0;
};

struct BakeStats {
    BakeOptions options;  ///< as used (form-factor defaults resolved in form_factors)
    BakeMethod method = BakeMethod::flat;  ///< the method that ran
    HierarchyStats hierarchy;              ///< hierarchical method only
    std::size_t patches = 0;
    std::size_t unknowns = 0;  ///< 2 per patch
    std::size_t shading_vertices = 0;
    float max_edge = 0;       ///< patch size used, scene units
    double diffuse_area = 0;  ///< sum of patch areas, scene units^2
    mesh::RepairReport repair;
    FormFactorStats form_factors;  ///< rays cast and lost, nonzeros, bytes, ...
    int iterations = 0;
    double final_residual = 0;
    bool converged = false;
    std::vector<ResidualSample> history;
    EnergyBalance energy;
    PhaseSeconds seconds;
    /// Flat method with contrast refinement: what the first pass found.
    struct Contrast {
        std::size_t first_pass_patches = 0;
        std::size_t over_threshold = 0;  ///< patches at or above the threshold
        std::size_t marked = 0;          ///< of those, refined within the budget
    } contrast;
};

struct Bake {
    std::uint64_t scene_hash = 0;             ///< mesh::Scene::content_hash() of the scene baked
    std::filesystem::path scene_source;       ///< the scene file, as given to the bake
    std::vector<std::string> material_names;  ///< Scene::materials names, by Patch::material
    mesh::PatchMesh patches;
    std::vector<Rgb> radiosity;  ///< per unknown (2 per patch), W/m^2, includes emittance
    std::vector<Rgb> indirect;   ///< per unknown, W/m^2: radiosity - emittance - direct
    VertexRadiance vertices;
    BakeStats stats;
    /// The scene's camera, for baked.glb; when empty baked.glb has no camera. run_bake leaves it
    /// empty (the caller that has the scene sets it); read_bake too, bake.bin does not keep it.
    std::optional<mesh::Camera> camera;
};

class BakeCheckpoint;

/// Bakes `scene`. Progress goes through `progress` with phases "patching", "form factors" and
/// "solve". With a `checkpoint` (flat method only; the hierarchical method ignores it) the
/// form-factor rows and solver states it holds are used and new ones are written to it, so the
/// result is the same bytes as a bake without one. Throws InputError on bad options or when the
/// scene has no diffuse surface.
Bake run_bake(const mesh::Scene& scene, const BakeOptions& options, const ProgressFn& progress = {},
              BakeCheckpoint* checkpoint = nullptr);

/// "flat", "hierarchical"; InputError on other names.
BakeMethod parse_bake_method(std::string_view name);

/// The method the measurements favour for `scene` (docs/radiosity.md, "Which method"):
/// hierarchical, unless a surface of the scene is a mirror or glass or the scene has a sky,
/// whose light only the flat method carries to diffuse surfaces.
BakeMethod preferred_method(const mesh::Scene& scene);
std::string_view bake_method_name(BakeMethod method);
/// What solved the bake, for plots and summaries: the flat method's solver ("gauss-seidel", ...)
/// or "hierarchical: Jacobi sweeps over links".
std::string_view solve_name(const BakeStats& stats);

/// Writes every file of `radbake bake` into the existing folder `dir`: radiosity.vtp, baked.ply,
/// baked.glb, bake.json and bake.bin, replaced as one unit (commit_bake_files): a kill at any
/// moment leaves the old bake or the new one. The caller holds the folder's BakeFolderLock.
void write_bake(const Bake& bake, const std::filesystem::path& dir, const BakeEventFn& event = {});

/// Reads DIR/bake.bin (the renderer's data; the new one while a commit is in progress, see
/// resolve_bake_file). `stats` holds only counts (patches, unknowns,
/// shading vertices, patch size). Throws InputError naming the file when it is missing, of
/// another format or version, truncated or corrupt (checksum).
Bake read_bake(const std::filesystem::path& dir);

}  // namespace radbake::radiosity
