// Synthetic rate records with known Allan parameters for the identification tests: white phase
// noise (quantization Q), white rate noise (N), flicker rate noise (bias instability B), a rate
// random walk (K) and a rate ramp (R), each from its own seeded stream.
//
// - Q: y += (e[k+1] − e[k]) / τ0 with e uniform on ±√12 Q / 2 (the rounding error of an angle
//   register of step √12 Q): white phase noise of σ = Q, whose Allan variance is exactly 3Q²/τ²
//   at every m ≥ 1 (the second difference of e has variance 6Q²).
// - N: y += N/√τ0 · w.
// - B: flicker rate noise from one white stream through a cascade of first-order pole–zero
//   sections (Keshner 1982, "1/f noise"; the "pinking filter"): poles spaced half a decade apart
//   from 1e-4 Hz, each zero √(10^½) above its pole, so the power falls by 10^½ per section: a
//   1/f spectrum from 1e-4 Hz to ~10 Hz with a fraction of a dB of ripple. A one-sided PSD h/f has
//   the flat Allan variance 2 ln2 · h (NIST SP 1065 Table 2), so B² = π h; h is computed from the
//   filter's response, and the filter is run 4 time constants of its slowest pole before the
//   record starts (stationary start).
// - K: a random walk with steps K √h every h = 1 s, linearly interpolated to the samples (the
//   interpolation changes its Allan variance by < 1e-3 relative for τ ≥ 30 s, and K only matters
//   at long τ).
// - R: y += R t.
#pragma once

#include <cmath>
#include <complex>
#include <cstdint>
#include <vector>

#include "rig/sim/normal.hpp"

namespace imurig::est::test {

struct FiveTerms {
  double tau0_s = 0.01;
  double duration_s = 25200.0;  // 7 h: τ up to 6300 s at m ≤ N/4
  double q = 0.0;               // unit·s
  double n = 0.0;               // unit/√s
  double b = 0.0;               // unit
  double k = 0.0;               // unit/s/√s
  double r = 0.0;               // unit/s²
};

class FlickerFilter {
 public:
  explicit FlickerFilter(double tau0_s) {
    const double two_pi = 2.0 * 3.14159265358979323846;
    for (int i = 0; i <= kSections - 1; ++i) {
      const double fp = 1e-4 * std::pow(10.0, 0.5 * i);
      const double fz = fp * std::pow(10.0, 0.25);
      poles_.push_back(std::exp(-two_pi * fp * tau0_s));
      zeros_.push_back(std::exp(-two_pi * fz * tau0_s));
    }
    x_prev_.assign(kSections, 0.0);
    y_prev_.assign(kSections, 0.0);
    // h = f · S(f) for unit white input, S(f) = 2 τ0 |H|² one-sided, averaged (log-uniformly)
    // over 1e-3 … 5 Hz, where the Allan variance of τ ∈ [0.05, 1000] s takes its weight.
    double sum = 0.0;
    int count = 0;
    for (double lf = -3.0; lf <= std::log10(5.0) + 1e-12; lf += 0.01) {
      const double f = std::pow(10.0, lf);
      const std::complex<double> z = std::polar(1.0, -two_pi * f * tau0_s);  // z⁻¹
      std::complex<double> h = 1.0;
      for (int i = 0; i < kSections; ++i) {
        h *= (1.0 - zeros_[static_cast<std::size_t>(i)] * z) /
             (1.0 - poles_[static_cast<std::size_t>(i)] * z);
      }
      sum += f * 2.0 * tau0_s * std::norm(h);
      ++count;
    }
    h_unit_ = sum / count;
  }

  /// One output sample for white input w.
  double step(double w) {
    double x = w;
    for (std::size_t i = 0; i < poles_.size(); ++i) {
      const double y = x - zeros_[i] * x_prev_[i] + poles_[i] * y_prev_[i];
      x_prev_[i] = x;
      y_prev_[i] = y;
      x = y;
    }
    return x;
  }

  /// Gain on unit white input that gives the flat Allan deviation 0.6642824703 · b.
  double gain_for(double b) const { return std::sqrt(b * b / (3.14159265358979323846 * h_unit_)); }

  /// Warm-up: 4 time constants of the slowest pole.
  double settle_s() const { return 4.0 / (2.0 * 3.14159265358979323846 * 1e-4); }

 private:
  static constexpr int kSections = 11;  // poles 1e-4 … 10 Hz
  std::vector<double> poles_, zeros_, x_prev_, y_prev_;
  double h_unit_ = 1.0;
};

inline std::vector<double> five_term_record(const FiveTerms& d, std::uint64_t seed) {
  const auto n = static_cast<std::size_t>(std::llround(d.duration_s / d.tau0_s));
  std::vector<double> y(n, 0.0);
  const double dt = d.tau0_s;
  if (d.n > 0.0) {
    sim::NormalGenerator g(sim::derive_seed(seed, 1));
    const double s = d.n / std::sqrt(dt);
    for (double& v : y) v += s * g.standard_normal();
  }
  if (d.q > 0.0) {
    // Rounding errors of the integrated angle: uniform on ±Δ/2 with Δ = √12 Q (variance Q²).
    sim::NormalGenerator g(sim::derive_seed(seed, 2));
    const double step = std::sqrt(12.0) * d.q;
    double e_prev = step * (g.uniform() - 0.5);
    for (double& v : y) {
      const double e = step * (g.uniform() - 0.5);
      v += (e - e_prev) / dt;
      e_prev = e;
    }
  }
  if (d.b > 0.0) {
    sim::NormalGenerator g(sim::derive_seed(seed, 3));
    FlickerFilter f(dt);
    const double gain = f.gain_for(d.b);
    const auto warm = static_cast<std::size_t>(f.settle_s() / dt);
    for (std::size_t i = 0; i < warm; ++i) f.step(g.standard_normal());
    for (double& v : y) v += gain * f.step(g.standard_normal());
  }
  if (d.k > 0.0) {
    sim::NormalGenerator g(sim::derive_seed(seed, 4));
    const double h = 1.0;
    const auto per = static_cast<std::size_t>(std::llround(h / dt));
    double b0 = 0.0;
    double b1 = d.k * std::sqrt(h) * g.standard_normal();
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = i % per;
      if (j == 0 && i > 0) {
        b0 = b1;
        b1 = b0 + d.k * std::sqrt(h) * g.standard_normal();
      }
      y[i] += b0 + (b1 - b0) * static_cast<double>(j) / static_cast<double>(per);
    }
  }
  if (d.r > 0.0) {
    for (std::size_t i = 0; i < n; ++i) y[i] += d.r * static_cast<double>(i) * dt;
  }
  return y;
}

}  // namespace imurig::est::test
