#pragma once
// Form factors between patch sides: the coupling matrix of the radiosity system
// B_u = E_u + rho_u H_u, H_u = sum_v F_uv B_v (Cohen & Wallace, eq. 2.7), where F_uv is the
// fraction of the power leaving side u that arrives at side v; by reciprocity it is also the
// factor by which B_v contributes to the irradiance of u. Unknowns are patch sides:
// u = 2 * patch + side (side 0 front, 1 back). docs/radiosity.md describes the estimators.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "mesh/math.h"
#include "mesh/patches.h"
#include "mesh/progress.h"
#include "mesh/scene.h"
#include "radiosity/ray_scene.h"

namespace radbake::radiosity {

inline constexpr int k_default_rays_per_patch = 576;
inline constexpr int k_default_emitter_rays_per_patch = 4096;
inline constexpr int k_default_emitter_receiver_samples = 9;
/// The analytic emitter exchange costs (emitting sides x receiver samples) shadow rays per
/// receiving side. Past this many (16 times the default gathering rays; a scene lit by large
/// glowing surfaces, such as a furnace) it is not used: there gathering rays see emitters well.
inline constexpr std::size_t k_analytic_emitter_budget = 4096;

struct FormFactorOptions {
    int rays_per_patch = 0;  ///< gathering rays per patch side; 0: k_default_rays_per_patch
    std::uint64_t seed = 1;
    bool specular_paths = true;  ///< rays continue through mirrors and glass
    int specular_depth = 8;      ///< most specular bounces a ray takes before it is dropped
    /// Exchange with emitters (front sides with E > 0) by the point-to-polygon form factor times
    /// shadow-ray visibility instead of by gathering rays, within k_analytic_emitter_budget.
    bool analytic_emitters = true;
    /// Stratified points per receiving side for the analytic emitter estimator (one shadow ray
    /// from each point to each emitter patch); 0: k_default_emitter_receiver_samples.
    int emitter_receiver_samples = 0;
    /// Rays shot from each emitter to find the light that reaches diffuse patches through mirrors
    /// and glass (caustics); 0: k_default_emitter_rays_per_patch. Only with specular_paths.
    int emitter_rays_per_patch = 0;
};

struct FormFactorStats {
    std::uint64_t rays_cast = 0;      ///< every ray segment traced (gathering, emitter, specular)
    std::uint64_t rays_lost = 0;      ///< gathering rays that left the scene
    std::uint64_t shadow_rays = 0;    ///< visibility rays of the analytic emitter estimator
    std::uint64_t specular_rays = 0;  ///< segments after a mirror or glass bounce
    std::uint64_t nonzeros = 0;       ///< scalar plus RGB entries
    std::uint64_t rgb_nonzeros = 0;   ///< entries that carry an RGB weight (specular paths)
    std::uint64_t bytes = 0;          ///< memory of the sparse matrix and its side arrays
    /// Share of the emitters' light arriving at its first diffuse surface that came through
    /// mirrors or glass (luminance-weighted); from emitter rays, or gathering rays without them.
    double specular_energy_fraction = 0.0;
    int rays_per_patch = 0;  ///< the value used (defaults resolved)
    int emitter_rays_per_patch = 0;
    int emitter_receiver_samples = 0;
    std::size_t emitters = 0;  ///< emitting unknowns
    double seconds = 0.0;      ///< wall time of compute_form_factors
};

/// One gathering row of F as compute_form_factors computes it: entries sorted by column and the
/// counts of its rays. A row depends only on the options, the patches and its index (each row
/// draws from its own random stream), so a row computed by another run is the same bytes.
struct FormFactorRow {
    std::vector<std::uint32_t> columns;
    std::vector<float> values;
    std::vector<std::uint32_t> rgb_columns;
    std::vector<Rgb> rgb_values;
    float lost = 0.0f;      ///< fraction of the row's rays that left the scene
    Rgb sky = Rgb::Zero();  ///< sky irradiance gathered by the escaping rays, W/m^2
    std::uint64_t rays = 0, lost_rays = 0, shadow_rays = 0, specular_rays = 0;
};

/// Keeps gathering rows across runs, so that an interrupted computation continues where it
/// stopped (a bake's checkpoint, checkpoint.h).
class FormFactorRowStore {
public:
    virtual ~FormFactorRowStore() = default;
    /// Rows computed by an earlier run: fills rows[0, n) (rows is sized to the unknowns) and
    /// returns n.
    virtual std::size_t restore(std::vector<FormFactorRow>& rows) = 0;
    /// Rows [first, first + rows.size()) have just been computed, in increasing order.
    virtual void computed(std::size_t first, std::span<const FormFactorRow> rows) = 0;
    /// Every row is computed.
    virtual void finished() = 0;
};

class FormFactors;
struct FormFactorOptions;
FormFactors compute_form_factors(const mesh::Scene& scene, const mesh::PatchMesh& patches,
                                 const FormFactorOptions& options, const ProgressFn& progress,
                                 FormFactorRowStore* store);

/// One entry of F: row `to` (the receiving side) gathers from column `from`.
struct FormFactorEntry {
    std::uint32_t row;
    std::uint32_t column;
    float value;
};
struct RgbFormFactorEntry {
    std::uint32_t row;
    std::uint32_t column;
    Rgb value;
};

/// Sparse F in compressed rows (32-bit float values), rows sorted by column. Entries for plain
/// diffuse exchange are scalar; entries for paths through mirrors and glass carry an RGB weight
/// (the specular throughput) and are kept in a second matrix of the same shape.
class FormFactors {
public:
    FormFactors() = default;
    /// Builds the matrices from entries in any order (duplicates are summed in a fixed order).
    /// `area` is per unknown; `lost` is the fraction of each row's rays that left the scene
    /// (empty: none). Throws InputError when a size does not match or an entry is out of range.
    FormFactors(std::size_t unknowns, std::vector<FormFactorEntry> entries,
                std::vector<RgbFormFactorEntry> rgb_entries, std::vector<float> area,
                std::vector<float> lost, FormFactorStats stats = {});

    std::size_t unknowns() const { return m_area.size(); }

    std::span<const std::uint32_t> columns(std::size_t row) const {
        return {m_columns.data() + m_row_start[row], m_columns.data() + m_row_start[row + 1]};
    }
    std::span<const float> values(std::size_t row) const {
        return {m_values.data() + m_row_start[row], m_values.data() + m_row_start[row + 1]};
    }
    std::span<const std::uint32_t> rgb_columns(std::size_t row) const {
        return {m_rgb_columns.data() + m_rgb_row_start[row],
                m_rgb_columns.data() + m_rgb_row_start[row + 1]};
    }
    std::span<const Rgb> rgb_values(std::size_t row) const {
        return {m_rgb_values.data() + m_rgb_row_start[row],
                m_rgb_values.data() + m_rgb_row_start[row + 1]};
    }

    /// F_uv per channel (scalar plus RGB part), 0 if absent.
    Rgb at(std::size_t row, std::size_t column) const;
    /// Sum of row u per channel: the fraction of the hemisphere of u that sees diffuse sides.
    Rgb row_sum(std::size_t row) const;
    /// Area of unknown u (scene units squared).
    float area(std::size_t u) const { return m_area[u]; }
    /// Fraction of the gathering rays of u that left the scene.
    float lost_fraction(std::size_t u) const { return m_lost[u]; }
    /// Fraction of the power leaving u that no row gathers, per channel:
    /// 1 - sum_w A_w F_wu / A_u. It is what leaves the discrete system through u (escape and
    /// absorption by mirrors); in expectation it equals the lost rays' share plus the specular
    /// absorption, but it closes the energy balance of the solved system exactly.
    const Rgb& unreceived_fraction(std::size_t u) const { return m_unreceived[u]; }
    /// Irradiance (W/m^2) that u's gathering rays collect from the sky: pi times the mean of
    /// sky radiance x specular throughput over the rays that leave the scene (zero without a
    /// sky). It enters the system as B_u = E_u + rho_u (S_u + sum_v F_uv B_v).
    Rgb sky_irradiance(std::size_t u) const { return m_sky.empty() ? Rgb::Zero() : m_sky[u]; }
    bool has_sky() const { return !m_sky.empty(); }

    const FormFactorStats& stats() const { return m_stats; }

    /// The raw compressed rows, for determinism checks and writers.
    std::span<const std::uint64_t> row_starts() const { return m_row_start; }
    std::span<const std::uint32_t> all_columns() const { return m_columns; }
    std::span<const float> all_values() const { return m_values; }
    std::span<const std::uint64_t> rgb_row_starts() const { return m_rgb_row_start; }
    std::span<const std::uint32_t> all_rgb_columns() const { return m_rgb_columns; }
    std::span<const Rgb> all_rgb_values() const { return m_rgb_values; }

private:
    friend FormFactors compute_form_factors(const mesh::Scene&, const mesh::PatchMesh&,
                                            const FormFactorOptions&, const ProgressFn&,
                                            FormFactorRowStore*);
    /// Derives the unreceived fractions and the size statistics from the rows.
    void finish();

    std::vector<std::uint64_t> m_row_start{0};
    std::vector<std::uint32_t> m_columns;
    std::vector<float> m_values;
    std::vector<std::uint64_t> m_rgb_row_start{0};
    std::vector<std::uint32_t> m_rgb_columns;
    std::vector<Rgb> m_rgb_values;
    std::vector<float> m_area;
    std::vector<float> m_lost;
    std::vector<Rgb> m_unreceived;
    std::vector<Rgb> m_sky;  ///< per unknown, empty when the scene has no sky
    FormFactorStats m_stats;
};

/// Estimates F for every patch side of `patches` (made from `scene`, whose mirror and dielectric
/// meshes and spheres take part as specular surfaces and occluders). Results are the same bytes
/// for any thread count. With a `store`, rows it restores are not computed again and every row
/// computed is handed to it. Throws InputError on bad options (rays_per_patch < 0, ...).
FormFactors compute_form_factors(const mesh::Scene& scene, const mesh::PatchMesh& patches,
                                 const FormFactorOptions& options, const ProgressFn& progress = {},
                                 FormFactorRowStore* store = nullptr);

/// The first rays of the gathering rows [first, first + count), exactly as compute_form_factors
/// casts them (the same points, directions and origins), row after row; for benchmarks that
/// trace them with RayScene alone.
std::vector<Ray> gathering_rays(const mesh::PatchMesh& patches, const FormFactorOptions& options,
                                std::uint32_t first, std::uint32_t count);

/// Point-to-polygon form factor (Lambert's contour integral; Baum, Rushmeier and Winget 1989):
/// the fraction of the cosine-weighted hemisphere of a receiver at `x` with unit normal `n` that
/// the triangle (a, b, c) covers, ignoring occlusion. The part below the receiver's horizon is
/// clipped away. Both sides of the triangle count; callers test the emitting side.
double point_triangle_form_factor(const Point3& x, const Vec3& n, const Point3& a, const Point3& b,
                                  const Point3& c);

}  // namespace radbake::radiosity
