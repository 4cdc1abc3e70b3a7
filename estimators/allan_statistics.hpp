// Statistics of Allan-variance estimates: the equivalent degrees of freedom (edf) of the
// overlapping estimator per power-law noise type, and χ² confidence intervals.
//
// An Allan-variance estimate σ̂² is treated as σ² χ²_ν / ν with ν the edf (NIST SP 1065, Riley
// 2008, §5.3 and eq. (45)), so the interval at confidence c is
//   σ² ∈ [ν σ̂² / χ²_ν((1+c)/2),  ν σ̂² / χ²_ν((1−c)/2)].
// The edf of the overlapping Allan variance comes from SP 1065's "simple formulae" (its Table 5;
// after Howe, Allan & Barnes 1981), with N the number of PHASE points (N = samples + 1) and m the
// averaging factor:
//   white PM    (N+1)(N−2m) / (2(N−m))
//   white FM    (3(N−1)/(2m) − 2(N−2)/N) · 4m²/(4m²+5)
//   flicker FM  2(N−2)/(2.3N−4.9) for m = 1, 5N²/(4m(N+3m)) for m ≥ 2
//   RW FM       (N−2)/m · ((N−1)² − 3m(N−1) + 4m²)/(N−3)²
#pragma once

#include <cstdint>

namespace imurig::est {

/// Power-law noise types by the exponent α of the rate PSD S_y(f) ∝ f^α (IEEE 1139). In inertial
/// terms: white PM = quantization (ADEV slope −1), white FM = angle/velocity random walk (−1/2),
/// flicker FM = bias instability (0), RW FM = rate random walk (+1/2).
enum class PowerLawNoise { kWhitePm, kWhiteFm, kFlickerFm, kRandomWalkFm };

/// SP 1065 Table 5 edf of the overlapping Allan variance at averaging factor m from n_phase
/// phase points. Requires 1 ≤ m and 2m < n_phase; the result is floored at 1 (the formulas are
/// approximations that can dip below 1 at the longest τ).
double overlapping_allan_edf(PowerLawNoise noise, std::int64_t n_phase, std::int64_t m);

/// edf of the NON-overlapping Allan variance from k averages of white FM: the k−1 first
/// differences of independent averages are correlated (lag-1 correlation −1/2), which gives
/// exactly E²/Var·2 = 2(k−1)²/(3k−4) (= 1 for k = 2).
double nonoverlapping_allan_edf(std::int64_t averages);

/// Regularised lower incomplete gamma function P(a, x) (Numerical Recipes §6.2: series below
/// x = a + 1, Lentz continued fraction above). a > 0, x ≥ 0.
double regularized_gamma_p(double a, double x);

/// χ² distribution function with `dof` degrees of freedom (dof > 0): P(dof/2, x/2).
double chi_squared_cdf(double x, double dof);

/// The p-quantile of χ²_dof (0 < p < 1, dof > 0): Wilson–Hilferty start, then safeguarded
/// Newton steps on chi_squared_cdf to 1e-12 relative.
double chi_squared_quantile(double p, double dof);

struct VarianceInterval {
  double lower = 0.0;
  double upper = 0.0;
};

/// SP 1065 eq. (45): the interval of a variance estimated as `variance` with `edf` degrees of
/// freedom at two-sided confidence `confidence` (e.g. 0.95).
VarianceInterval variance_interval(double variance, double edf, double confidence);

}  // namespace imurig::est
