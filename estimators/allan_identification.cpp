#include "estimators/allan_identification.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace imurig::est {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTwoLn2OverPi = 0.4412712003053032;  // 2 ln 2 / π = kBiasInstabilityFactor²

using Theta = std::array<double, kNoiseTermCount>;  // squared coefficients

struct Point {
  double tau = 0.0;
  double avar = 0.0;
  double avar_upper = 0.0;  // upper confidence limit of the point (white-FM edf of the curve)
  std::int64_t m = 0;
  std::array<double, kNoiseTermCount> basis{};
  std::array<double, kNoiseTermCount> edf{};  // per term's noise type
};

double model(const Point& p, const Theta& theta) {
  double sum = 0.0;
  for (std::size_t j = 0; j < kNoiseTermCount; ++j) sum += theta[j] * p.basis[j];
  return sum;
}

// Minimises Σ_i (1 − Σ_j θ_j f_ij / σ̂²_i)² over θ ≥ 0 by solving every subset of the enabled
// terms without the constraint and keeping the best feasible solution (exact NNLS for five
// unknowns: at most 31 small least-squares problems).
Theta initial_fit(const std::vector<Point>& points, const std::array<bool, kNoiseTermCount>& on) {
  Theta best{};
  double best_cost = std::numeric_limits<double>::infinity();
  const auto n = static_cast<Eigen::Index>(points.size());
  for (unsigned mask = 1; mask < (1u << kNoiseTermCount); ++mask) {
    std::vector<std::size_t> cols;
    bool allowed = true;
    for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
      if (mask & (1u << j)) {
        if (!on[j]) allowed = false;
        cols.push_back(j);
      }
    }
    if (!allowed || static_cast<Eigen::Index>(cols.size()) > n) continue;
    Eigen::MatrixXd a(n, static_cast<Eigen::Index>(cols.size()));
    for (Eigen::Index i = 0; i < n; ++i) {
      const Point& p = points[static_cast<std::size_t>(i)];
      for (std::size_t c = 0; c < cols.size(); ++c) {
        a(i, static_cast<Eigen::Index>(c)) = p.basis[cols[c]] / p.avar;
      }
    }
    // Column scaling: the basis functions span many decades over τ.
    const Eigen::VectorXd scale = a.colwise().norm().transpose();
    if ((scale.array() <= 0.0).any()) continue;
    const Eigen::MatrixXd as = a * scale.cwiseInverse().asDiagonal();
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n);
    const Eigen::VectorXd sol = as.colPivHouseholderQr().solve(ones);
    if (!sol.allFinite() || (sol.array() <= 0.0).any()) continue;
    const double cost = (as * sol - ones).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best.fill(0.0);
      for (std::size_t c = 0; c < cols.size(); ++c) {
        best[cols[c]] = sol[static_cast<Eigen::Index>(c)] / scale[static_cast<Eigen::Index>(c)];
      }
    }
  }
  return best;
}

struct Window {
  std::size_t first = 0;
  std::size_t last = 0;  // inclusive
  bool valid = false;
};

// Longest run of consecutive points where term j holds at least `dominance` of the variance.
Window dominant_window(const std::vector<Point>& points, const Theta& theta, std::size_t j,
                       double dominance) {
  Window best;
  std::size_t run_start = 0;
  bool in_run = false;
  for (std::size_t i = 0; i <= points.size(); ++i) {
    bool dominant = false;
    if (i < points.size()) {
      const double total = model(points[i], theta);
      dominant = total > 0.0 && theta[j] * points[i].basis[j] >= dominance * total;
    }
    if (dominant && !in_run) {
      run_start = i;
      in_run = true;
    } else if (!dominant && in_run) {
      in_run = false;
      if (!best.valid || i - 1 - run_start > best.last - best.first) {
        best = {run_start, i - 1, true};
      }
    }
  }
  return best;
}

Window given_window(const std::vector<Point>& points, const TauWindow& w, NoiseTerm term) {
  if (!(std::isfinite(w.lower_s) && std::isfinite(w.upper_s) && w.lower_s > 0.0 &&
        w.upper_s >= w.lower_s)) {
    throw std::invalid_argument("noise identification: window for " + std::string(to_string(term)) +
                                " must be finite with 0 < lower <= upper");
  }
  Window out;
  // A relative tolerance so that a window typed from printed τ values includes its end points.
  const double lo = w.lower_s * (1.0 - 1e-9);
  const double hi = w.upper_s * (1.0 + 1e-9);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].tau < lo || points[i].tau > hi) continue;
    if (!out.valid) out.first = i;
    out.last = i;
    out.valid = true;
  }
  if (!out.valid) {
    throw std::invalid_argument("noise identification: window [" + std::to_string(w.lower_s) +
                                ", " + std::to_string(w.upper_s) + "] s for " +
                                std::string(to_string(term)) + " contains no τ of the curve (" +
                                std::to_string(points.front().tau) + " … " +
                                std::to_string(points.back().tau) + " s)");
  }
  return out;
}

// Share of term j in the model at point p, floored so that a term whose value passes through
// zero during the iteration keeps some weight.
double share(const Point& p, const Theta& theta, std::size_t j) {
  const double total = model(p, theta);
  if (!(total > 0.0)) return 1.0;
  return std::max(0.05, theta[j] * p.basis[j] / total);
}

double fixed_slope_estimate(const std::vector<Point>& points, const Window& w, const Theta& theta,
                            std::size_t j) {
  double num = 0.0;
  double den = 0.0;
  for (std::size_t i = w.first; i <= w.last; ++i) {
    const Point& p = points[i];
    const double others = model(p, theta) - theta[j] * p.basis[j];
    const double s = share(p, theta, j);
    const double weight = p.edf[j] * s * s;
    num += weight * (p.avar - others) / p.basis[j];
    den += weight;
  }
  return den > 0.0 ? num / den : 0.0;
}

double free_slope(const std::vector<Point>& points, const Window& w) {
  if (w.last == w.first) return kNaN;
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  double n = 0.0;
  for (std::size_t i = w.first; i <= w.last; ++i) {
    const double x = std::log10(points[i].tau);
    const double y = 0.5 * std::log10(points[i].avar);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    n += 1.0;
  }
  const double den = n * sxx - sx * sx;
  return den > 0.0 ? (n * sxy - sx * sy) / den : kNaN;
}

double relative_residual(const std::vector<Point>& points, std::size_t first, std::size_t last,
                         const Theta& theta) {
  double sum = 0.0;
  double n = 0.0;
  for (std::size_t i = first; i <= last; ++i) {
    const double m = model(points[i], theta);
    if (!(m > 0.0)) continue;
    const double r = std::sqrt(points[i].avar / m) - 1.0;
    sum += r * r;
    n += 1.0;
  }
  return n > 0.0 ? std::sqrt(sum / n) : kNaN;
}

void check_options(const IdentifyOptions& o) {
  if (!(o.dominance > 0.0 && o.dominance <= 1.0)) {
    throw std::invalid_argument("noise identification: dominance must be in (0, 1]");
  }
  if (o.min_points < 1) {
    throw std::invalid_argument("noise identification: min_points must be >= 1");
  }
  if (!(o.confidence > 0.0 && o.confidence < 1.0)) {
    throw std::invalid_argument("noise identification: confidence must be in (0, 1)");
  }
  if (o.iterations < 1) {
    throw std::invalid_argument("noise identification: iterations must be >= 1");
  }
}

}  // namespace

std::string_view to_string(NoiseTerm term) {
  switch (term) {
    case NoiseTerm::kQuantization:
      return "quantization";
    case NoiseTerm::kRandomWalk:
      return "random_walk";
    case NoiseTerm::kBiasInstability:
      return "bias_instability";
    case NoiseTerm::kRateRandomWalk:
      return "rate_random_walk";
    case NoiseTerm::kRateRamp:
      return "rate_ramp";
  }
  return "?";
}

std::string_view symbol(NoiseTerm term) {
  static constexpr std::array<std::string_view, kNoiseTermCount> kSymbols = {"Q", "N", "B", "K",
                                                                             "R"};
  return kSymbols[term_index(term)];
}

double adev_slope(NoiseTerm term) {
  static constexpr std::array<double, kNoiseTermCount> kSlopes = {-1.0, -0.5, 0.0, 0.5, 1.0};
  return kSlopes[term_index(term)];
}

double avar_basis(NoiseTerm term, double tau_s) {
  switch (term) {
    case NoiseTerm::kQuantization:
      return 3.0 / (tau_s * tau_s);
    case NoiseTerm::kRandomWalk:
      return 1.0 / tau_s;
    case NoiseTerm::kBiasInstability:
      return kTwoLn2OverPi;
    case NoiseTerm::kRateRandomWalk:
      return tau_s / 3.0;
    case NoiseTerm::kRateRamp:
      return 0.5 * tau_s * tau_s;
  }
  return 0.0;
}

double readoff_tau_s(NoiseTerm term) {
  switch (term) {
    case NoiseTerm::kQuantization:
      return std::sqrt(3.0);
    case NoiseTerm::kRandomWalk:
      return 1.0;
    case NoiseTerm::kBiasInstability:
      return kNaN;
    case NoiseTerm::kRateRandomWalk:
      return 3.0;
    case NoiseTerm::kRateRamp:
      return std::sqrt(2.0);
  }
  return kNaN;
}

PowerLawNoise noise_type(NoiseTerm term) {
  switch (term) {
    case NoiseTerm::kQuantization:
      return PowerLawNoise::kWhitePm;
    case NoiseTerm::kRandomWalk:
      return PowerLawNoise::kWhiteFm;
    case NoiseTerm::kBiasInstability:
      return PowerLawNoise::kFlickerFm;
    case NoiseTerm::kRateRandomWalk:
    case NoiseTerm::kRateRamp:
      // A ramp is deterministic: the scatter of its read-off comes from the random-walk noise
      // that accompanies it at long τ, so its interval uses the random-walk edf (conservative).
      return PowerLawNoise::kRandomWalkFm;
  }
  return PowerLawNoise::kWhiteFm;
}

std::string_view to_string(TermStatus status) {
  switch (status) {
    case TermStatus::kIdentified:
      return "identified";
    case TermStatus::kUpperBound:
      return "upper_bound";
    case TermStatus::kDisabled:
      return "disabled";
    case TermStatus::kGiven:
      return "given";
  }
  return "?";
}

double NoiseIdentification::model_avar(double tau_s) const {
  double sum = 0.0;
  for (const TermEstimate& t : terms) {
    if (t.status == TermStatus::kIdentified) sum += t.value * t.value * avar_basis(t.term, tau_s);
  }
  return sum;
}

double NoiseIdentification::asymptote_adev(NoiseTerm term, double tau_s) const {
  const double v = terms[term_index(term)].value;
  return std::sqrt(v * v * avar_basis(term, tau_s));
}

NoiseIdentification identify_noise_terms(const AllanCurve& curve, const IdentifyOptions& options) {
  check_options(options);
  if (curve.points.size() < 3) {
    throw std::invalid_argument("noise identification: the Allan curve has " +
                                std::to_string(curve.points.size()) +
                                " τ values; at least 3 are needed (record too short)");
  }
  const std::int64_t n_phase = curve.samples + 1;
  std::vector<Point> points;
  points.reserve(curve.points.size());
  bool any_positive = false;
  for (const AllanPoint& a : curve.points) {
    if (!(std::isfinite(a.avar) && std::isfinite(a.tau_s) && a.tau_s > 0.0 && a.avar >= 0.0)) {
      throw std::invalid_argument("noise identification: non-finite or negative point at m = " +
                                  std::to_string(a.m));
    }
    if (a.avar <= 0.0) continue;  // an exactly zero point carries no relative information
    any_positive = true;
    Point p;
    p.tau = a.tau_s;
    p.avar = a.avar;
    p.avar_upper = a.adev_upper * a.adev_upper;
    p.m = a.m;
    for (NoiseTerm t : kNoiseTerms) {
      const std::size_t j = term_index(t);
      p.basis[j] = avar_basis(t, a.tau_s);
      p.edf[j] = curve.overlapping && 2 * a.m < n_phase
                     ? overlapping_allan_edf(noise_type(t), n_phase, a.m)
                     : a.edf;
    }
    points.push_back(p);
  }
  if (!any_positive) {
    throw std::invalid_argument(
        "noise identification: the Allan deviation is zero at every τ (a constant series: "
        "nothing to identify)");
  }
  if (points.size() < 3) {
    throw std::invalid_argument(
        "noise identification: fewer than 3 τ values with a non-zero "
        "deviation");
  }

  // 1. Windows from the first fit, or as given.
  Theta theta = initial_fit(points, options.enabled);
  std::array<Window, kNoiseTermCount> windows{};
  for (NoiseTerm t : kNoiseTerms) {
    const std::size_t j = term_index(t);
    if (!options.enabled[j]) continue;
    if (options.windows[j]) {
      windows[j] = given_window(points, *options.windows[j], t);
    } else if (theta[j] > 0.0) {
      const Window w = dominant_window(points, theta, j, options.dominance);
      if (w.valid && static_cast<int>(w.last - w.first + 1) >= options.min_points) windows[j] = w;
    }
  }
  for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
    if (!windows[j].valid) {
      theta[j] = 0.0;
    } else if (!(theta[j] > 0.0)) {
      // A given window for a term the first fit left out: start from the bare read-off.
      const Point& p = points[(windows[j].first + windows[j].last) / 2];
      theta[j] = 0.5 * p.avar / p.basis[j];
    }
  }

  // 2. Read-off with the neighbours subtracted, until the values settle.
  for (int it = 0; it < options.iterations; ++it) {
    double change = 0.0;
    for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
      if (!windows[j].valid) continue;
      const double next = std::max(0.0, fixed_slope_estimate(points, windows[j], theta, j));
      const double scale = std::max(theta[j], next);
      if (scale > 0.0) change = std::max(change, std::abs(next - theta[j]) / scale);
      theta[j] = next;
    }
    if (change < 1e-12) break;
  }

  // 3. Intervals. Own part: the χ² interval of the variance at the window's most informative
  // point, carried over to the term with the others fixed. Neighbour part: a point's read-off
  // moves by (f_l/f_j) δc²_l when a neighbour moves by δc²_l; the largest ratio over the window,
  // S_jl, bounds the move of the windowed estimate (conservative: the errors of neighbouring
  // terms are correlated through the overlapping data and the joint fit), and the neighbours'
  // deviations are added in quadrature — an upward error of a neighbour lowers the term, so
  // lower and upper sides swap. A few passes propagate the neighbours' own totals (a
  // contraction: in j's window every neighbour holds the smaller share).
  std::array<bool, kNoiseTermCount> identified{};
  for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
    identified[j] = options.enabled[j] && windows[j].valid && theta[j] > 0.0;
    if (!identified[j]) theta[j] = 0.0;
  }
  const double tail = 0.5 * (1.0 - options.confidence);
  std::array<double, kNoiseTermCount> own_lo{}, own_hi{};
  std::array<std::size_t, kNoiseTermCount> best{};
  std::array<std::array<double, kNoiseTermCount>, kNoiseTermCount> sens{};
  for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
    if (!identified[j]) continue;
    const Window& w = windows[j];
    double best_info = -1.0;
    double weight_sum = 0.0;
    for (std::size_t i = w.first; i <= w.last; ++i) {
      const double s = share(points[i], theta, j);
      const double info = points[i].edf[j] * s * s;
      if (info > best_info) {
        best_info = info;
        best[j] = i;
      }
      weight_sum += info;
      for (std::size_t l = 0; l < kNoiseTermCount; ++l) {
        if (l != j && identified[l]) sens[j][l] += info * points[i].basis[l] / points[i].basis[j];
      }
    }
    for (double& v : sens[j]) v /= weight_sum;
    const Point& p = points[best[j]];
    const double nu = p.edf[j];
    const double total = model(p, theta);
    own_lo[j] = total * (1.0 - nu / chi_squared_quantile(1.0 - tail, nu)) / p.basis[j];
    own_hi[j] = total * (nu / chi_squared_quantile(tail, nu) - 1.0) / p.basis[j];
  }
  std::array<double, kNoiseTermCount> tot_lo = own_lo, tot_hi = own_hi;
  for (int pass = 0; pass < 5; ++pass) {
    std::array<double, kNoiseTermCount> lo = own_lo, hi = own_hi;
    for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
      if (!identified[j]) continue;
      double lo2 = own_lo[j] * own_lo[j];
      double hi2 = own_hi[j] * own_hi[j];
      for (std::size_t l = 0; l < kNoiseTermCount; ++l) {
        if (l == j || !identified[l]) continue;
        lo2 += std::pow(sens[j][l] * tot_hi[l], 2);
        hi2 += std::pow(sens[j][l] * tot_lo[l], 2);
      }
      lo[j] = std::sqrt(lo2);
      hi[j] = std::sqrt(hi2);
    }
    tot_lo = lo;
    tot_hi = hi;
  }

  // 4. Results and bounds.
  NoiseIdentification out;
  for (NoiseTerm t : kNoiseTerms) {
    const std::size_t j = term_index(t);
    TermEstimate& e = out.terms[j];
    e.term = t;
    e.slope = kNaN;
    e.residual = kNaN;
    e.interval_tau_s = kNaN;
    e.interval_edf = kNaN;
    e.window = {kNaN, kNaN};
    if (!options.enabled[j]) {
      e.status = TermStatus::kDisabled;
      continue;
    }
    const Window& w = windows[j];
    if (identified[j]) {
      e.status = TermStatus::kIdentified;
      e.value = std::sqrt(theta[j]);
      e.window = {points[w.first].tau, points[w.last].tau};
      e.points = static_cast<int>(w.last - w.first + 1);
      e.window_given = options.windows[j].has_value();
      e.slope = free_slope(points, w);
      e.residual = relative_residual(points, w.first, w.last, theta);
      e.lower = std::sqrt(std::max(0.0, theta[j] - tot_lo[j]));
      e.upper = std::sqrt(theta[j] + tot_hi[j]);
      e.interval_tau_s = points[best[j]].tau;
      e.interval_edf = points[best[j]].edf[j];
      if (e.lower <= 0.0) {
        // The 95 % interval reaches zero: the data cannot tell this term from its absence, so it
        // is reported as what it is, an upper bound (IEEE 952-1997 C.1 reads terms only where
        // their slope is significant).
        e.status = TermStatus::kUpperBound;
        e.value = e.upper;
      }
    } else {
      // Upper bound: the asymptote may not exceed any point's upper confidence limit.
      double bound2 = std::numeric_limits<double>::infinity();
      for (const Point& p : points) bound2 = std::min(bound2, p.avar_upper / p.basis[j]);
      e.status = TermStatus::kUpperBound;
      e.value = std::sqrt(bound2);
      e.lower = 0.0;
      e.upper = e.value;
    }
  }
  out.residual = relative_residual(points, 0, points.size() - 1, theta);
  return out;
}

}  // namespace imurig::est
