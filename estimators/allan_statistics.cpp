#include "estimators/allan_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace imurig::est {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// log Γ(x) for x > 0 by the Stirling series after shifting x above 10 (error < 1e-15 there).
// Own implementation because std::lgamma writes the global `signgam` (not thread-safe).
double log_gamma(double x) {
  double shift = 0.0;
  while (x < 10.0) {
    shift += std::log(x);
    x += 1.0;
  }
  const double inv = 1.0 / x;
  const double inv2 = inv * inv;
  // Stirling: (x − ½) ln x − x + ½ ln 2π + 1/(12x) − 1/(360x³) + 1/(1260x⁵) − 1/(1680x⁷).
  const double series =
      inv * (1.0 / 12.0 - inv2 * (1.0 / 360.0 - inv2 * (1.0 / 1260.0 - inv2 / 1680.0)));
  return (x - 0.5) * std::log(x) - x + 0.91893853320467274178 + series - shift;
}

// exp(−x + a ln x − ln Γ(a)): the common prefactor of the series and the continued fraction.
double gamma_prefactor(double a, double x) {
  return std::exp(-x + a * std::log(x) - log_gamma(a));
}

// The terms of both expansions decay like exp(−n²/2a) near x ≈ a: allow O(√a) iterations.
int max_iterations(double a) {
  return 200 + static_cast<int>(20.0 * std::sqrt(a));
}

double gamma_p_series(double a, double x) {
  double term = 1.0 / a;
  double sum = term;
  const int limit = max_iterations(a);
  for (int n = 1; n < limit; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * kEps) break;
  }
  return sum * gamma_prefactor(a, x);
}

// Q(a, x) = 1 − P(a, x) by the modified Lentz continued fraction (Numerical Recipes §6.2).
double gamma_q_fraction(double a, double x) {
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  const int limit = max_iterations(a);
  for (int i = 1; i < limit; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEps) break;
  }
  return gamma_prefactor(a, x) * h;
}

// Standard normal quantile (Acklam's rational approximation, |relative error| < 1.2e-9): only
// the starting point of the χ² Newton iteration.
double normal_quantile(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  if (p < kLow) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - kLow) return -normal_quantile(1.0 - p);
  const double q = p - 0.5;
  const double r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

double chi_squared_pdf(double x, double dof) {
  if (x <= 0.0) return 0.0;
  const double k = 0.5 * dof;
  return std::exp((k - 1.0) * std::log(x) - 0.5 * x - k * 0.69314718055994530942 - log_gamma(k));
}

}  // namespace

double overlapping_allan_edf(PowerLawNoise noise, std::int64_t n_phase, std::int64_t m) {
  if (m < 1 || 2 * m >= n_phase) {
    throw std::invalid_argument("overlapping_allan_edf: need 1 <= m and 2m < N (m = " +
                                std::to_string(m) + ", N = " + std::to_string(n_phase) + ")");
  }
  const auto n = static_cast<double>(n_phase);
  const auto md = static_cast<double>(m);
  double edf = 1.0;
  switch (noise) {
    case PowerLawNoise::kWhitePm:
      edf = (n + 1.0) * (n - 2.0 * md) / (2.0 * (n - md));
      break;
    case PowerLawNoise::kWhiteFm:
      edf = (3.0 * (n - 1.0) / (2.0 * md) - 2.0 * (n - 2.0) / n) * 4.0 * md * md /
            (4.0 * md * md + 5.0);
      break;
    case PowerLawNoise::kFlickerFm:
      edf = m == 1 ? 2.0 * (n - 2.0) / (2.3 * n - 4.9) : 5.0 * n * n / (4.0 * md * (n + 3.0 * md));
      break;
    case PowerLawNoise::kRandomWalkFm:
      edf = n > 3.0
                ? (n - 2.0) / md * ((n - 1.0) * (n - 1.0) - 3.0 * md * (n - 1.0) + 4.0 * md * md) /
                      ((n - 3.0) * (n - 3.0))
                : 1.0;
      break;
  }
  return std::max(1.0, edf);
}

double nonoverlapping_allan_edf(std::int64_t averages) {
  if (averages < 2) {
    throw std::invalid_argument("nonoverlapping_allan_edf: need at least 2 averages, got " +
                                std::to_string(averages));
  }
  const auto k = static_cast<double>(averages);
  return 2.0 * (k - 1.0) * (k - 1.0) / (3.0 * k - 4.0);
}

double regularized_gamma_p(double a, double x) {
  if (!(a > 0.0) || !std::isfinite(a) || !(x >= 0.0)) {
    throw std::invalid_argument("regularized_gamma_p: need a > 0 and x >= 0");
  }
  if (x == 0.0) return 0.0;
  if (std::isinf(x)) return 1.0;
  if (x < a + 1.0) return std::min(1.0, gamma_p_series(a, x));
  return std::clamp(1.0 - gamma_q_fraction(a, x), 0.0, 1.0);
}

double chi_squared_cdf(double x, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("chi_squared_cdf: dof must be > 0");
  if (x <= 0.0) return 0.0;
  return regularized_gamma_p(0.5 * dof, 0.5 * x);
}

double chi_squared_quantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("chi_squared_quantile: need 0 < p < 1");
  if (!(dof > 0.0) || !std::isfinite(dof)) {
    throw std::invalid_argument("chi_squared_quantile: dof must be finite and > 0");
  }
  // Wilson–Hilferty: (χ²/k)^(1/3) is nearly normal with mean 1 − 2/(9k), variance 2/(9k).
  const double v = 2.0 / (9.0 * dof);
  const double wh = dof * std::pow(std::max(1e-3, 1.0 - v + normal_quantile(p) * std::sqrt(v)), 3);
  // Bracket the root, then Newton steps kept inside the bracket (bisection when they leave it).
  double lo = 0.0;
  double hi = std::max(wh, 1e-300);
  while (chi_squared_cdf(hi, dof) < p) {
    lo = hi;
    hi *= 2.0;
  }
  double x = std::clamp(wh, lo, hi);
  if (x <= lo) x = 0.5 * (lo + hi);
  for (int i = 0; i < 200; ++i) {
    const double f = chi_squared_cdf(x, dof) - p;
    if (f < 0.0) {
      lo = x;
    } else {
      hi = x;
    }
    const double slope = chi_squared_pdf(x, dof);
    double next = slope > 0.0 ? x - f / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= 1e-13 * x || hi - lo <= 1e-14 * hi) return next;
    x = next;
  }
  return x;
}

VarianceInterval variance_interval(double variance, double edf, double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("variance_interval: confidence must be in (0, 1)");
  }
  const double tail = 0.5 * (1.0 - confidence);
  return {edf * variance / chi_squared_quantile(1.0 - tail, edf),
          edf * variance / chi_squared_quantile(tail, edf)};
}

}  // namespace imurig::est
