#pragma once
// Pearson's chi-square goodness-of-fit test for binned samples, as pbrt and Mitsuba test their
// warps: bins with small expected counts are pooled, and the p-value comes from the regularised
// upper incomplete gamma function Q(dof / 2, statistic / 2).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace radbake::test {

/// Q(a, x) = Gamma(a, x) / Gamma(a): series for x < a + 1, else Lentz's continued fraction
/// (Numerical Recipes, 6.2).
inline double regularized_gamma_q(double a, double x) {
    if (x <= 0.0) return 1.0;
    const double log_prefix = -x + a * std::log(x) - std::lgamma(a);
    if (x < a + 1.0) {
        double term = 1.0 / a, sum = term;
        for (int n = 1; n < 100000; ++n) {
            term *= x / (a + n);
            sum += term;
            if (std::fabs(term) < std::fabs(sum) * 1e-15) break;
        }
        return 1.0 - sum * std::exp(log_prefix);
    }
    constexpr double tiny = 1e-300;
    double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
    for (int i = 1; i < 100000; ++i) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::fabs(d) < tiny) d = tiny;
        c = b + an / c;
        if (std::fabs(c) < tiny) c = tiny;
        d = 1.0 / d;
        const double delta = d * c;
        h *= delta;
        if (std::fabs(delta - 1.0) < 1e-15) break;
    }
    return std::exp(log_prefix) * h;
}

struct ChiSquareResult {
    double statistic = 0.0;
    int degrees_of_freedom = 0;
    double p_value = 1.0;
    /// Observations in bins with (numerically) zero expectation: any is a failure.
    double impossible = 0.0;
};

/// Pools bins (in order of expected count) until each pool expects at least `min_expected`.
inline ChiSquareResult chi_square(const std::vector<double>& observed,
                                  const std::vector<double>& expected, double min_expected = 5.0) {
    ChiSquareResult r;
    std::vector<std::size_t> order(observed.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return expected[a] < expected[b]; });
    double pool_obs = 0.0, pool_exp = 0.0;
    int bins = 0;
    for (std::size_t i : order) {
        if (expected[i] <= 1e-9) {
            r.impossible += observed[i];
            continue;
        }
        pool_obs += observed[i];
        pool_exp += expected[i];
        if (pool_exp >= min_expected) {
            r.statistic += (pool_obs - pool_exp) * (pool_obs - pool_exp) / pool_exp;
            ++bins;
            pool_obs = pool_exp = 0.0;
        }
    }
    if (pool_exp > 0.0) {
        r.statistic += (pool_obs - pool_exp) * (pool_obs - pool_exp) / pool_exp;
        ++bins;
    }
    r.degrees_of_freedom = std::max(1, bins - 1);
    r.p_value = regularized_gamma_q(0.5 * r.degrees_of_freedom, 0.5 * r.statistic);
    return r;
}

/// Significance level for one of `tests` tests so that all together keep `alpha` (Sidak).
inline double sidak_alpha(double alpha, int tests) {
    return 1.0 - std::pow(1.0 - alpha, 1.0 / tests);
}

}  // namespace radbake::test
