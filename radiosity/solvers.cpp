#include "radiosity/solvers.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "mesh/errors.h"

namespace radbake::radiosity {
namespace {

using Rgbd = Eigen::Array3d;
constexpr std::size_t k_solver_row_grain = 256;

using Clock = std::chrono::steady_clock;

/// H_u = sum_v F_uv B_v (scalar and RGB entries), in double.
Rgbd gather(const FormFactors& ff, std::size_t u, const std::vector<Rgb>& b) {
    double h0 = 0.0, h1 = 0.0, h2 = 0.0;
    const auto cols = ff.columns(u);
    const auto vals = ff.values(u);
    for (std::size_t k = 0; k < cols.size(); ++k) {
        const Rgb& bv = b[cols[k]];
        const double f = vals[k];
        h0 += f * bv[0];
        h1 += f * bv[1];
        h2 += f * bv[2];
    }
    Rgbd h(h0, h1, h2);
    const auto rcols = ff.rgb_columns(u);
    const auto rvals = ff.rgb_values(u);
    for (std::size_t k = 0; k < rcols.size(); ++k) {
        h += rvals[k].cast<double>() * b[rcols[k]].cast<double>();
    }
    return h;
}

struct System {
    const FormFactors& ff;
    std::vector<Rgb> emittance, reflectance;
    std::vector<double> area;
    Rgbd norm;  ///< sum_u A_u E_u per channel (1 where zero, to avoid dividing by it)
};

/// Irradiance of every unknown and the relative residual per channel, in a fixed order.
std::array<double, 3> residual_and_irradiance(const System& sys, const std::vector<Rgb>& b,
                                              std::vector<Rgbd>& h) {
    const std::size_t n = b.size();
    h.resize(n);
    std::vector<Rgbd> r(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, k_solver_row_grain),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t u = range.begin(); u < range.end(); ++u) {
                              h[u] = gather(sys.ff, u, b);
                              const Rgbd next = sys.emittance[u].cast<double>() +
                                                sys.reflectance[u].cast<double>() * h[u];
                              r[u] = sys.area[u] * (next - b[u].cast<double>()).abs();
                          }
                      });
    Rgbd sum = Rgbd::Zero();
    for (const Rgbd& x : r) sum += x;
    sum /= sys.norm;
    return {sum[0], sum[1], sum[2]};
}

double largest(const std::array<double, 3>& r) { return std::max({r[0], r[1], r[2]}); }

/// The sweeps a solve will take in all, extrapolated from the history's last convergence factor
/// (largest channel), so the progress bar's total and ETA mean something; max_iterations while
/// there is no factor yet.
std::uint64_t expected_sweeps(const std::vector<ResidualSample>& history, double tolerance,
                              int max_iterations) {
    const auto cap = static_cast<std::uint64_t>(max_iterations);
    const std::uint64_t done = history.size();  // at least the sweeps reported so far
    if (history.size() < 2) return std::max(cap, done);
    const double now = largest(history.back().residual);
    const double before = largest(history[history.size() - 2].residual);
    if (!(now > tolerance)) return std::max<std::uint64_t>(done, 1);
    if (!(before > 0.0) || !(now < before)) return std::max(cap, done);
    const double more = std::ceil(std::log(now / tolerance) / std::log(before / now));
    return std::clamp<std::uint64_t>(done + static_cast<std::uint64_t>(more), done,
                                     std::max(cap, done));
}

/// The loop Jacobi and Gauss-Seidel share: residual and history, stop at the tolerance, one
/// sweep, progress. `sweep(b, h)` updates b from the irradiance h gathered from it.
template <class Sweep>
void iterate(const System& sys, const SolverOptions& options, std::vector<Rgb>& b,
             RadiositySolution& out, Clock::time_point start, const ProgressFn& progress,
             Sweep&& sweep) {
    std::vector<Rgbd> h;
    int first = 0;
    if (options.start != nullptr) {
        if (options.start->radiosity.size() != b.size() ||
            options.start->history.size() != static_cast<std::size_t>(options.start->iteration) ||
            options.start->iteration < 0) {
            throw InputError("solver start state: sizes do not match the system");
        }
        first = options.start->iteration;
        b = options.start->radiosity;
        out.history = options.start->history;
        out.iterations = first;
    }
    for (int it = first; it < options.max_iterations; ++it) {
        if (options.on_sweep) options.on_sweep(it, b, out.history);
        const auto res = residual_and_irradiance(sys, b, h);
        out.history.push_back({it, seconds_since(start), res});
        if (options.intermediate) options.intermediate(it, b);
        if (largest(res) <= options.tolerance) return;
        sweep(b, h);
        out.iterations = it + 1;
        if (progress) {
            progress("solve", static_cast<std::uint64_t>(it + 1),
                     expected_sweeps(out.history, options.tolerance, options.max_iterations));
        }
    }
}

void solve_jacobi(const System& sys, const SolverOptions& options, std::vector<Rgb>& b,
                  RadiositySolution& out, Clock::time_point start, const ProgressFn& progress) {
    std::vector<Rgb> next(b.size());
    iterate(sys, options, b, out, start, progress,
            [&](std::vector<Rgb>& current, const std::vector<Rgbd>& h) {
                for (std::size_t u = 0; u < current.size(); ++u) {
                    next[u] =
                        (sys.emittance[u].cast<double>() + sys.reflectance[u].cast<double>() * h[u])
                            .cast<float>();
                }
                std::swap(current, next);
            });
}

void solve_gauss_seidel(const System& sys, const SolverOptions& options, std::vector<Rgb>& b,
                        RadiositySolution& out, Clock::time_point start,
                        const ProgressFn& progress) {
    // Each unknown gathers from the values updated earlier in the same sweep, so h is not used.
    iterate(sys, options, b, out, start, progress,
            [&](std::vector<Rgb>& current, const std::vector<Rgbd>&) {
                for (std::size_t u = 0; u < current.size(); ++u) {
                    current[u] = (sys.emittance[u].cast<double>() +
                                  sys.reflectance[u].cast<double>() * gather(sys.ff, u, current))
                                     .cast<float>();
                }
            });
}

/// Columns of F (the rows that gather from each unknown): what a shot from v reaches.
struct Columns {
    std::vector<std::uint64_t> start;
    std::vector<std::uint32_t> rows;
    std::vector<Rgb> values;  ///< F_uv per channel
};

Columns transpose(const FormFactors& ff) {
    const std::size_t n = ff.unknowns();
    Columns c;
    c.start.assign(n + 1, 0);
    for (std::size_t u = 0; u < n; ++u) {
        for (const std::uint32_t v : ff.columns(u)) ++c.start[v + 1];
        for (const std::uint32_t v : ff.rgb_columns(u)) ++c.start[v + 1];
    }
    for (std::size_t v = 0; v < n; ++v) c.start[v + 1] += c.start[v];
    c.rows.resize(c.start[n]);
    c.values.resize(c.start[n]);
    std::vector<std::uint64_t> fill(c.start.begin(), c.start.end() - 1);
    for (std::size_t u = 0; u < n; ++u) {
        const auto cols = ff.columns(u);
        const auto vals = ff.values(u);
        for (std::size_t k = 0; k < cols.size(); ++k) {
            const std::uint64_t at = fill[cols[k]]++;
            c.rows[at] = static_cast<std::uint32_t>(u);
            c.values[at] = Rgb::Constant(vals[k]);
        }
        const auto rcols = ff.rgb_columns(u);
        const auto rvals = ff.rgb_values(u);
        for (std::size_t k = 0; k < rcols.size(); ++k) {
            const std::uint64_t at = fill[rcols[k]]++;
            c.rows[at] = static_cast<std::uint32_t>(u);
            c.values[at] = rvals[k];
        }
    }
    return c;
}

/// Max-tree over the unknowns' shooting priorities: the largest leaf in O(1), updates O(log n).
class MaxTree {
public:
    explicit MaxTree(std::size_t n) : m_size(1) {
        while (m_size < n) m_size *= 2;
        m_key.assign(2 * m_size, -1.0);
    }
    void set(std::size_t i, double key) {
        std::size_t node = i + m_size;
        m_key[node] = key;
        for (node /= 2; node >= 1; node /= 2) {
            m_key[node] = std::max(m_key[2 * node], m_key[2 * node + 1]);
        }
    }
    double top() const { return m_key[1]; }
    std::size_t arg_top() const {
        std::size_t node = 1;
        while (node < m_size)
            node = m_key[2 * node] >= m_key[2 * node + 1] ? 2 * node : 2 * node + 1;
        return node - m_size;
    }

private:
    std::size_t m_size;
    std::vector<double> m_key;
};

/// Southwell iteration (progressive refinement by shooting, Cohen et al. 1988): the unknown
/// whose unshot radiosity contributes most to the residual shoots it to every side that gathers
/// from it. With F and rho non-negative the residual is exactly sum_v W_v dB_v, where
/// W_v = sum_u A_u rho_u F_uv, so it is kept up to date shot by shot.
void solve_progressive(const System& sys, const SolverOptions& options, std::vector<Rgb>& b,
                       RadiositySolution& out, Clock::time_point start,
                       const ProgressFn& progress) {
    const std::size_t n = b.size();
    const Columns cols = transpose(sys.ff);
    std::vector<Rgbd> weight(n, Rgbd::Zero());
    for (std::size_t v = 0; v < n; ++v) {
        for (std::uint64_t k = cols.start[v]; k < cols.start[v + 1]; ++k) {
            const std::uint32_t u = cols.rows[k];
            weight[v] +=
                sys.area[u] * sys.reflectance[u].cast<double>() * cols.values[k].cast<double>();
        }
        weight[v] /= sys.norm;
    }
    std::vector<Rgbd> unshot(n);
    MaxTree tree(n);
    Rgbd residual = Rgbd::Zero();
    for (std::size_t v = 0; v < n; ++v) {
        unshot[v] = sys.emittance[v].cast<double>();
        residual += weight[v] * unshot[v];
        tree.set(v, (weight[v] * unshot[v]).sum());
    }
    std::vector<Rgbd> bd(n);
    for (std::size_t v = 0; v < n; ++v) bd[v] = b[v].cast<double>();

    // Ambient term for intermediate results: the unshot power spread uniformly over the sides
    // that can receive light and reflected 1 / (1 - rho_avg) times (Cohen et al. 1988).
    // Only sides that gather from something can ever receive light, so only they share it.
    std::vector<std::uint8_t> receives(n, 0);
    double total_area = 0.0;
    Rgbd rho_avg = Rgbd::Zero();
    for (std::size_t u = 0; u < n; ++u) {
        receives[u] = !sys.ff.columns(u).empty() || !sys.ff.rgb_columns(u).empty();
        if (!receives[u]) continue;
        total_area += sys.area[u];
        rho_avg += sys.area[u] * sys.reflectance[u].cast<double>();
    }
    if (total_area > 0.0) rho_avg /= total_area;
    const Rgbd overall = 1.0 / (1.0 - rho_avg.min(0.999999));
    std::vector<Rgb> shown(n);
    auto record = [&](int it) {
        out.history.push_back({it, seconds_since(start), {residual[0], residual[1], residual[2]}});
        if (!options.intermediate) return;
        Rgbd unshot_power = Rgbd::Zero();
        for (std::size_t v = 0; v < n; ++v) unshot_power += sys.area[v] * unshot[v];
        const Rgbd ambient =
            total_area > 0.0 ? Rgbd(overall * unshot_power / total_area) : Rgbd::Zero();
        for (std::size_t u = 0; u < n; ++u) {
            const Rgbd lit =
                receives[u] ? Rgbd(sys.reflectance[u].cast<double>() * ambient) : Rgbd::Zero();
            shown[u] = (bd[u] + lit).cast<float>();
        }
        options.intermediate(it, shown);
    };

    const std::uint64_t shots_per_iteration = std::max<std::size_t>(n, 1);
    const std::uint64_t max_shots =
        static_cast<std::uint64_t>(options.max_iterations) * shots_per_iteration;
    record(0);
    std::uint64_t shots = 0;
    while (residual.maxCoeff() > options.tolerance && shots < max_shots && tree.top() > 0.0) {
        const std::size_t v = tree.arg_top();
        const Rgbd shoot = unshot[v];
        residual -= weight[v] * shoot;
        unshot[v] = Rgbd::Zero();
        tree.set(v, 0.0);
        for (std::uint64_t k = cols.start[v]; k < cols.start[v + 1]; ++k) {
            const std::uint32_t u = cols.rows[k];
            const Rgbd d =
                sys.reflectance[u].cast<double>() * cols.values[k].cast<double>() * shoot;
            bd[u] += d;
            unshot[u] += d;
            residual += weight[u] * d;
            tree.set(u, (weight[u] * unshot[u]).sum());
        }
        ++shots;
        if (shots % shots_per_iteration == 0) {
            // Re-sum the residual so rounding in the running total cannot build up.
            residual = Rgbd::Zero();
            for (std::size_t u = 0; u < n; ++u) residual += weight[u] * unshot[u];
            const int it = static_cast<int>(shots / shots_per_iteration);
            for (std::size_t u = 0; u < n; ++u) b[u] = bd[u].cast<float>();
            record(it);
            if (progress) {
                progress("solve", static_cast<std::uint64_t>(it),
                         expected_sweeps(out.history, options.tolerance, options.max_iterations));
            }
        }
    }
    for (std::size_t u = 0; u < n; ++u) b[u] = bd[u].cast<float>();
    out.iterations = static_cast<int>((shots + shots_per_iteration - 1) / shots_per_iteration);
    if (shots % shots_per_iteration != 0) record(out.iterations);
}

}  // namespace

std::vector<Rgb> unknown_emittance(const mesh::PatchMesh& patches) {
    std::vector<Rgb> e(2 * patches.patches.size(), Rgb::Zero());
    for (std::size_t i = 0; i < patches.patches.size(); ++i)
        e[2 * i] = patches.patches[i].emittance;
    return e;
}

std::vector<Rgb> unknown_reflectance(const mesh::PatchMesh& patches) {
    std::vector<Rgb> r(2 * patches.patches.size());
    for (std::size_t i = 0; i < patches.patches.size(); ++i) {
        r[2 * i] = r[2 * i + 1] = patches.patches[i].reflectance;
    }
    return r;
}

RadiositySolution solve(const mesh::PatchMesh& patches, const FormFactors& form_factors,
                        const SolverOptions& options, const ProgressFn& progress) {
    if (!(options.tolerance > 0.0)) {
        throw InputError("solver options: tolerance must be > 0, got " +
                         std::to_string(options.tolerance));
    }
    if (options.max_iterations < 1) {
        throw InputError("solver options: max_iterations must be >= 1, got " +
                         std::to_string(options.max_iterations));
    }
    const std::size_t n = 2 * patches.patches.size();
    if (form_factors.unknowns() != n) {
        throw std::invalid_argument("solve: form factors have " +
                                    std::to_string(form_factors.unknowns()) +
                                    " unknowns, the patches " + std::to_string(n));
    }
    const auto start = Clock::now();
    System sys{form_factors, unknown_emittance(patches), unknown_reflectance(patches), {}, {}};
    // The sky's light, reflected once, is a source like emittance: the system solved is
    // B = (E + rho S) + rho F B (form_factors.h). E alone stays for the direct part and the
    // energy report.
    const std::vector<Rgb> emittance = sys.emittance;
    if (form_factors.has_sky()) {
        for (std::size_t u = 0; u < n; ++u) {
            sys.emittance[u] += sys.reflectance[u] * form_factors.sky_irradiance(u);
        }
    }
    sys.area.resize(n);
    Rgbd emitted = Rgbd::Zero(), source = Rgbd::Zero();
    for (std::size_t u = 0; u < n; ++u) {
        sys.area[u] = form_factors.area(u);
        emitted += sys.area[u] * emittance[u].cast<double>();
        source += sys.area[u] * sys.emittance[u].cast<double>();
    }
    sys.norm = (source > 0.0).select(source, Rgbd::Ones());

    RadiositySolution out;
    std::vector<Rgb> b = sys.emittance;
    switch (options.method) {
        case SolverMethod::jacobi:
            solve_jacobi(sys, options, b, out, start, progress);
            break;
        case SolverMethod::gauss_seidel:
            solve_gauss_seidel(sys, options, b, out, start, progress);
            break;
        case SolverMethod::progressive:
            solve_progressive(sys, options, b, out, start, progress);
            break;
    }

    // Final state: exact residual, irradiance, the direct part and the energy balance.
    std::vector<Rgbd> h;
    const auto res = residual_and_irradiance(sys, b, h);
    out.final_residual = largest(res);
    out.converged = out.final_residual <= options.tolerance;
    out.direct.assign(n, Rgb::Zero());
    Rgbd absorbed = Rgbd::Zero(), escaped = Rgbd::Zero(), escaped_rays = Rgbd::Zero();
    Rgbd sky_received = Rgbd::Zero();
    for (std::size_t u = 0; u < n; ++u) {
        const auto cols = form_factors.columns(u);
        const auto vals = form_factors.values(u);
        Rgbd direct = Rgbd::Zero();
        for (std::size_t k = 0; k < cols.size(); ++k) {
            direct += static_cast<double>(vals[k]) * emittance[cols[k]].cast<double>();
        }
        out.direct[u] = (sys.reflectance[u].cast<double>() * direct).cast<float>();
        const Rgbd sky = form_factors.sky_irradiance(u).cast<double>();
        sky_received += sys.area[u] * sky;
        absorbed += sys.area[u] * (1.0 - sys.reflectance[u].cast<double>()) * (h[u] + sky);
        escaped +=
            sys.area[u] * b[u].cast<double>() * form_factors.unreceived_fraction(u).cast<double>();
        escaped_rays +=
            sys.area[u] * b[u].cast<double>() * static_cast<double>(form_factors.lost_fraction(u));
    }
    for (int c = 0; c < 3; ++c) {
        out.energy.emitted[static_cast<std::size_t>(c)] = emitted[c];
        out.energy.absorbed[static_cast<std::size_t>(c)] = absorbed[c];
        out.energy.escaped[static_cast<std::size_t>(c)] = escaped[c];
        out.energy.escaped_rays[static_cast<std::size_t>(c)] = escaped_rays[c];
        out.energy.sky_received[static_cast<std::size_t>(c)] = sky_received[c];
    }
    out.radiosity = std::move(b);
    return out;
}

SolverMethod parse_solver_method(std::string_view name) {
    if (name == "jacobi") return SolverMethod::jacobi;
    if (name == "gauss-seidel" || name == "gauss_seidel") return SolverMethod::gauss_seidel;
    if (name == "progressive") return SolverMethod::progressive;
    throw InputError("solver method: unknown name '" + std::string(name) +
                     "' (expected jacobi, gauss-seidel or progressive)");
}

std::string_view solver_method_name(SolverMethod method) {
    switch (method) {
        case SolverMethod::jacobi:
            return "jacobi";
        case SolverMethod::gauss_seidel:
            return "gauss-seidel";
        case SolverMethod::progressive:
            return "progressive";
    }
    return "gauss-seidel";
}

}  // namespace radbake::radiosity
