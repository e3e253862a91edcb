#pragma once
// Solvers of the radiosity system B_u = E_u + rho_u sum_v F_uv B_v, per RGB channel, with
// sidedness: unknown u = 2 * patch + side, emittance on front unknowns only.
#include <array>
#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "mesh/math.h"
#include "mesh/patches.h"
#include "mesh/progress.h"
#include "radiosity/form_factors.h"

namespace radbake::radiosity {

enum class SolverMethod { jacobi, gauss_seidel, progressive };

/// Called with the current estimate each time a ResidualSample is recorded; for progressive
/// refinement the estimate includes the ambient term (Cohen et al. 1988).
using IntermediateFn = std::function<void(int iteration, std::span<const Rgb> radiosity)>;

struct ResidualSample {
    int iteration;
    double seconds;                  ///< since the solve started
    std::array<double, 3> residual;  ///< relative, per channel
};

/// A Jacobi or Gauss-Seidel solve after `iteration` sweeps, enough to continue it to the same
/// bytes: the estimate and the residual history of the sweeps before (a bake's checkpoint).
struct SolverState {
    int iteration = 0;
    std::vector<Rgb> radiosity;  ///< per unknown, W/m^2
    std::vector<ResidualSample> history;
};

/// Called before each sweep's residual with the sweeps done, the estimate and the history so far.
using SweepFn = std::function<void(int iteration, std::span<const Rgb> radiosity,
                                   std::span<const ResidualSample> history)>;

struct SolverOptions {
    SolverMethod method = SolverMethod::gauss_seidel;
    /// Stop when every channel's relative residual sum_u A_u |E_u + rho_u H_u - B_u| /
    /// sum_u A_u E_u is at most this.
    double tolerance = 1e-4;
    /// Sweeps for Jacobi and Gauss-Seidel; for progressive refinement one iteration is as many
    /// shots as there are unknowns.
    int max_iterations = 10000;
    IntermediateFn intermediate;
    /// Jacobi and Gauss-Seidel only (progressive refinement ignores both): continue from this
    /// state instead of from B = E, and report the state before each sweep.
    const SolverState* start = nullptr;
    SweepFn on_sweep;
};

/// Watts (scene units^2 * W/m^2), per channel. emitted + sky_received = absorbed + escaped up to
/// the solver's residual (times the source power).
struct EnergyBalance {
    std::array<double, 3> emitted{};  ///< sum_u E_u A_u
    /// Sky power arriving at diffuse sides straight or through mirrors and glass: sum_u S_u A_u
    /// (FormFactors::sky_irradiance); zero without a sky.
    std::array<double, 3> sky_received{};
    std::array<double, 3> absorbed{};  ///< by diffuse sides: sum_u (1 - rho_u) H_u A_u
    /// Power that no diffuse side receives: sum_u B_u A_u FormFactors::unreceived_fraction(u),
    /// the lost rays' share plus what mirrors absorb, as the discrete system sees it.
    std::array<double, 3> escaped{};
    /// Estimate, from the gathering rays, of the part of `escaped` that only left through lost
    /// rays: sum_u B_u A_u lost_u. Differs from `escaped` by Monte Carlo error and by light
    /// absorbed in mirrors.
    std::array<double, 3> escaped_rays{};
};

struct RadiositySolution {
    std::vector<Rgb> radiosity;  ///< per unknown, W/m^2, includes emittance (front side only)
    /// Per unknown: rho * H_direct, light reflected straight from emitters (not through mirrors
    /// or glass); indirect = radiosity - emittance - direct.
    std::vector<Rgb> direct;
    int iterations = 0;
    double final_residual = 0.0;  ///< the largest channel's relative residual at the end
    bool converged = false;
    std::vector<ResidualSample> history;
    EnergyBalance energy;
};

/// Emittance per unknown (front sides E, back sides 0) and reflectance per unknown.
std::vector<Rgb> unknown_emittance(const mesh::PatchMesh& patches);
std::vector<Rgb> unknown_reflectance(const mesh::PatchMesh& patches);

/// Solves for B. `form_factors` must have 2 * patches.patches.size() unknowns.
/// Throws InputError on bad options (tolerance <= 0, max_iterations < 1).
RadiositySolution solve(const mesh::PatchMesh& patches, const FormFactors& form_factors,
                        const SolverOptions& options, const ProgressFn& progress = {});

/// "jacobi", "gauss-seidel" (or "gauss_seidel"), "progressive"; InputError on other names.
SolverMethod parse_solver_method(std::string_view name);
std::string_view solver_method_name(SolverMethod method);

}  // namespace radbake::radiosity
