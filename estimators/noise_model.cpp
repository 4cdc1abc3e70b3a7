#include "estimators/noise_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "estimators/sensor_noise.hpp"

namespace imurig::est {
namespace {

constexpr double kTwoLn2OverPi = kBiasInstabilityFactor * kBiasInstabilityFactor;

void check_term(const TermValue& v, const std::string& field) {
  if (!(std::isfinite(v.value) && v.value >= 0.0)) {
    throw std::invalid_argument("noise model: " + field + " must be finite and >= 0");
  }
  const bool has_lower = !std::isnan(v.lower);
  const bool has_upper = !std::isnan(v.upper);
  if (has_lower && !(std::isfinite(v.lower) && v.lower >= 0.0 && v.lower <= v.value)) {
    throw std::invalid_argument("noise model: " + field +
                                " interval lower end must be in [0, value]");
  }
  if (has_upper && !(std::isfinite(v.upper) && v.upper >= v.value)) {
    throw std::invalid_argument("noise model: " + field + " interval upper end must be >= value");
  }
}

}  // namespace

std::string_view to_string(ImuTriad triad) {
  return triad == ImuTriad::kGyro ? "gyro" : "acc";
}

Vec3 TriadNoise::values(NoiseTerm t) const {
  return Vec3(axes[0].value(t), axes[1].value(t), axes[2].value(t));
}

void TriadNoise::set_all(NoiseTerm t, double value) {
  set(t, Vec3::Constant(value));
}

void TriadNoise::set(NoiseTerm t, const Vec3& values) {
  for (int a = 0; a < 3; ++a) {
    TermValue v;
    v.value = values[a];
    v.status = TermStatus::kGiven;
    axes[static_cast<std::size_t>(a)][t] = v;
  }
}

void NoiseModel::validate() const {
  if (!(std::isfinite(update_rate_hz) && update_rate_hz > 0.0)) {
    throw std::invalid_argument("noise model: update_rate_hz must be finite and > 0");
  }
  static constexpr char kAxes[] = "xyz";
  for (ImuTriad triad : {ImuTriad::kGyro, ImuTriad::kAcc}) {
    for (std::size_t a = 0; a < 3; ++a) {
      const AxisNoise& axis = this->triad(triad).axes[a];
      for (NoiseTerm t : kNoiseTerms) {
        check_term(axis[t], std::string(to_string(triad)) + "." + kAxes[a] + "." +
                                std::string(to_string(t)));
      }
      const double tau = axis.bias_instability_tau_s;
      if (!std::isnan(tau) && !(std::isfinite(tau) && tau > 0.0)) {
        throw std::invalid_argument("noise model: " + std::string(to_string(triad)) + "." +
                                    kAxes[a] + ".bias_instability_tau_s must be > 0 or unknown");
      }
    }
  }
}

AxisNoise axis_noise(const NoiseIdentification& id) {
  AxisNoise out;
  for (NoiseTerm t : kNoiseTerms) {
    const TermEstimate& e = id[t];
    TermValue& v = out[t];
    v.status = e.status;
    v.value = e.status == TermStatus::kDisabled ? 0.0 : e.value;
    if (e.status == TermStatus::kIdentified || e.status == TermStatus::kUpperBound) {
      v.lower = e.lower;
      v.upper = e.upper;
    }
    if (e.status == TermStatus::kIdentified) {
      v.window_lower_s = e.window.lower_s;
      v.window_upper_s = e.window.upper_s;
    }
  }
  const TermEstimate& b = id[NoiseTerm::kBiasInstability];
  if (b.status == TermStatus::kIdentified) {
    out.bias_instability_tau_s = std::sqrt(b.window.lower_s * b.window.upper_s);
  }
  return out;
}

NoiseModel paper_noise_model() {
  const NoiseDensities n = paper_noise();
  NoiseModel m;
  m.update_rate_hz = 1.0 / kImuSamplePeriodS;
  for (NoiseTerm t : kNoiseTerms) {
    m.gyro.set_all(t, 0.0);
    m.acc.set_all(t, 0.0);
  }
  m.gyro.set(NoiseTerm::kRandomWalk, n.gyro_white);
  m.gyro.set(NoiseTerm::kRateRandomWalk, n.gyro_bias_walk);
  m.acc.set(NoiseTerm::kRandomWalk, n.acc_white);
  m.acc.set(NoiseTerm::kRateRandomWalk, n.acc_bias_walk);
  return m;
}

FilterNoise filter_noise(const NoiseModel& model) {
  model.validate();
  const double dt = 1.0 / model.update_rate_hz;
  FilterNoise f;
  for (std::size_t a = 0; a < 3; ++a) {
    const AxisNoise& g = model.gyro.axes[a];
    const auto i = static_cast<Eigen::Index>(a);
    f.gyro_noise[i] = g.value(NoiseTerm::kRandomWalk);
    double walk2 = std::pow(g.value(NoiseTerm::kRateRandomWalk), 2);
    const TermValue& b = g[NoiseTerm::kBiasInstability];
    if (b.status == TermStatus::kIdentified && std::isfinite(g.bias_instability_tau_s)) {
      walk2 += 3.0 * kTwoLn2OverPi * b.value * b.value / g.bias_instability_tau_s;
    }
    f.gyro_bias_walk[i] = std::sqrt(walk2);
    const AxisNoise& acc = model.acc.axes[a];
    const double n = acc.value(NoiseTerm::kRandomWalk);
    const double q = acc.value(NoiseTerm::kQuantization);
    f.acc_sigma = std::max(f.acc_sigma, std::sqrt(n * n / dt + 2.0 * q * q / (dt * dt)));
  }
  return f;
}

void apply_noise_model(const NoiseModel& model, EskfBaseParams& params) {
  const FilterNoise f = filter_noise(model);
  params.gyro_noise = f.gyro_noise;
  params.gyro_bias_walk = f.gyro_bias_walk;
  params.acc_sigma = f.acc_sigma;
}

void apply_noise_model(const NoiseModel& model, MahonyParams& params) {
  params.acc_sigma_mps2 = filter_noise(model).acc_sigma;
}

ConventionalUnit conventional_unit(ImuTriad triad, NoiseTerm term) {
  if (triad == ImuTriad::kGyro) {
    switch (term) {
      case NoiseTerm::kQuantization:
        return {kRadToDeg, "deg"};
      case NoiseTerm::kRandomWalk:
        return {kRadToDeg * 60.0, "deg/sqrt(h)"};
      case NoiseTerm::kBiasInstability:
        return {kRadToDeg * 3600.0, "deg/h"};
      case NoiseTerm::kRateRandomWalk:
        return {kRadToDeg * 3600.0 * 60.0, "deg/h/sqrt(h)"};
      case NoiseTerm::kRateRamp:
        return {kRadToDeg * 3600.0 * 3600.0, "deg/h^2"};
    }
  }
  const double mg = 1000.0 / kStandardGravity;
  switch (term) {
    case NoiseTerm::kQuantization:
      return {1.0, "m/s"};
    case NoiseTerm::kRandomWalk:
      return {60.0, "m/s/sqrt(h)"};
    case NoiseTerm::kBiasInstability:
      return {mg, "mg"};
    case NoiseTerm::kRateRandomWalk:
      return {mg * 60.0, "mg/sqrt(h)"};
    case NoiseTerm::kRateRamp:
      return {mg * 3600.0, "mg/h"};
  }
  return {};
}

std::string_view si_unit(ImuTriad triad, NoiseTerm term) {
  static constexpr std::array<std::string_view, kNoiseTermCount> kGyro = {
      "rad", "rad/s/sqrt(Hz)", "rad/s", "rad/s^2/sqrt(Hz)", "rad/s^2"};
  static constexpr std::array<std::string_view, kNoiseTermCount> kAcc = {
      "m/s", "m/s^2/sqrt(Hz)", "m/s^2", "m/s^3/sqrt(Hz)", "m/s^3"};
  return triad == ImuTriad::kGyro ? kGyro[term_index(term)] : kAcc[term_index(term)];
}

}  // namespace imurig::est
