// Identification of the five IEEE 952 noise terms from an Allan-deviation curve by their slopes
// and read-off points (IEEE 952-1997 Annex C; El-Sheimy, Hou, Niu 2008, Table 1):
//
//   term                     Allan variance       ADEV slope   read at
//   quantization Q           3Q²/τ²               −1           σ(√3) = Q
//   random walk N (ARW/VRW)  N²/τ                 −1/2         σ(1 s) = N
//   bias instability B       (2 ln2/π) B²         0            flat part = 0.6642824703 B
//   rate random walk K       K²τ/3                +1/2         σ(3 s) = K
//   rate ramp R              R²τ²/2               +1           σ(√2) = R
//
// Units with τ in s and the rate in u (rad/s or m/s²): Q in u·s, N in u/√s (= u/√Hz), B in u,
// K in u/s/√s (= u/s/√Hz), R in u/s².
//
// Procedure.
// 1. Windows. A first fit of the whole model to the curve, non-negative least squares on the
//    relative residuals (every subset of the enabled terms is solved and the best feasible one
//    kept), gives each term's share of the variance at every τ. A term's fit window is the
//    longest run of consecutive τ where its share is at least `dominance` (there the curve's
//    slope is the term's slope); a term without a run of `min_points` is not identified. A window
//    can be given instead (IdentifyOptions::windows).
// 2. Read-off. In its window the term's asymptote, of fixed slope, is fitted to the curve with
//    the other terms' asymptotes subtracted: c² = Σ w_i (σ̂²_i − others_i)/f(τ_i) / Σ w_i with
//    inverse-variance weights w_i = ν_i s_i² (ν_i the edf of the term's noise type, s_i its share),
//    repeated for all terms until they agree (Gauss–Seidel). This is the graphical read-off of
//    the references done numerically; subtracting the neighbours removes the bias a crossover
//    region would add.
// 3. Interval. At the window's most informative point (largest ν s²) the χ² interval of the
//    variance (SP 1065 eq. (45), edf of the term's noise type: white PM for Q, white FM for N,
//    flicker FM for B, random-walk FM for K and R) is carried over to the term; the neighbours'
//    intervals are added in quadrature, scaled by the largest ratio f_l/f_j of their asymptotes
//    over the window (how far a neighbour's error moves the read-off). The windowed estimate is
//    at least as precise as that single point, so the interval is conservative.
// 4. Terms not identified get an upper bound instead: the largest value whose asymptote stays
//    under the upper confidence limit of every point of the curve.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

#include "estimators/allan_deviation.hpp"
#include "estimators/allan_statistics.hpp"

namespace imurig::est {

enum class NoiseTerm {
  kQuantization = 0,
  kRandomWalk,
  kBiasInstability,
  kRateRandomWalk,
  kRateRamp
};

inline constexpr std::size_t kNoiseTermCount = 5;
inline constexpr std::array<NoiseTerm, kNoiseTermCount> kNoiseTerms = {
    NoiseTerm::kQuantization, NoiseTerm::kRandomWalk, NoiseTerm::kBiasInstability,
    NoiseTerm::kRateRandomWalk, NoiseTerm::kRateRamp};

/// √(2 ln 2 / π): the flat ADEV of flicker rate noise is this times B.
inline constexpr double kBiasInstabilityFactor = 0.6642824703;

inline constexpr std::size_t term_index(NoiseTerm t) {
  return static_cast<std::size_t>(t);
}

/// "quantization", "random_walk", "bias_instability", "rate_random_walk", "rate_ramp".
std::string_view to_string(NoiseTerm term);
/// "Q", "N", "B", "K", "R".
std::string_view symbol(NoiseTerm term);
/// Log-log slope of the term's ADEV asymptote: −1, −1/2, 0, +1/2, +1.
double adev_slope(NoiseTerm term);
/// Allan variance per unit coefficient²: 3/τ², 1/τ, 2 ln2/π, τ/3, τ²/2.
double avar_basis(NoiseTerm term, double tau_s);
/// τ at which the asymptote equals the coefficient: √3, 1, NaN (flat), 3, √2 s.
double readoff_tau_s(NoiseTerm term);
/// Power-law noise type that sets the edf of the term's interval.
PowerLawNoise noise_type(NoiseTerm term);

enum class TermStatus {
  kIdentified,  // fitted in its window; value ± interval
  kUpperBound,  // not dominant anywhere: value is an upper bound, interval [0, value]
  kDisabled,    // excluded from the model by the options
  kGiven,       // not from an identification (set by hand or read from a file)
};
std::string_view to_string(TermStatus status);

struct TauWindow {
  double lower_s = 0.0;
  double upper_s = 0.0;
};

struct IdentifyOptions {
  std::array<bool, kNoiseTermCount> enabled = {true, true, true, true, true};
  /// Fit windows to use instead of the automatic ones (τ in s, inclusive).
  std::array<std::optional<TauWindow>, kNoiseTermCount> windows;
  /// Share of the model variance that makes a τ part of a term's automatic window.
  double dominance = 0.5;
  /// Fewest τ points of an automatic window.
  int min_points = 3;
  /// Two-sided confidence of the term intervals.
  double confidence = 0.95;
  /// Gauss–Seidel sweeps of the read-off (it stops earlier once the values settle).
  int iterations = 50;
};

struct TermEstimate {
  NoiseTerm term = NoiseTerm::kQuantization;
  TermStatus status = TermStatus::kDisabled;
  double value = 0.0;  // coefficient (units above); for kUpperBound the bound
  double lower = 0.0;  // confidence interval of the coefficient
  double upper = 0.0;
  TauWindow window;             // fit window actually used (the τ of its first and last point)
  int points = 0;               // τ points in the window
  bool window_given = false;    // from IdentifyOptions::windows
  double slope = 0.0;           // free log-log slope of the measured ADEV over the window
  double residual = 0.0;        // RMS of σ̂/σ_model − 1 over the window
  double interval_tau_s = 0.0;  // the point the interval comes from, and its edf
  double interval_edf = 0.0;
};

struct NoiseIdentification {
  std::array<TermEstimate, kNoiseTermCount> terms;
  double residual = 0.0;  // RMS of σ̂/σ_model − 1 over the whole curve

  const TermEstimate& operator[](NoiseTerm t) const { return terms[term_index(t)]; }
  /// Model Allan variance at τ: the sum of the identified terms (bounds excluded).
  double model_avar(double tau_s) const;
  /// ADEV asymptote of one term, √(basis · value²) (any status).
  double asymptote_adev(NoiseTerm term, double tau_s) const;
};

/// Identifies the terms of `curve`. Throws std::invalid_argument for a curve with fewer than 3
/// points, a non-finite value, a deviation that is zero at every τ (a constant series), a given
/// window that contains no τ of the curve or is inverted, or bad options.
NoiseIdentification identify_noise_terms(const AllanCurve& curve,
                                         const IdentifyOptions& options = {});

}  // namespace imurig::est
