#include "rig/sim/noise_model_sim.hpp"

#include <cmath>
#include <utility>

#include "rig/io/float_format.hpp"

namespace imurig::sim {
namespace {

using est::NoiseTerm;
using est::TermStatus;

// Peak of a first-order Gauss–Markov ADEV: 0.61736 σ at τ = 1.8926 T_c.
constexpr double kGaussMarkovPeak = 0.61736;
constexpr double kGaussMarkovPeakTau = 1.8926;

bool usable(const est::TermValue& v) {
  return v.status == TermStatus::kIdentified || v.status == TermStatus::kGiven;
}

double used(const est::AxisNoise& axis, NoiseTerm t) {
  return usable(axis[t]) ? axis[t].value : 0.0;
}

std::string vec_text(const Vec3& v) {
  return io::format_shortest(v.x()) + "," + io::format_shortest(v.y()) + "," +
         io::format_shortest(v.z());
}

void apply_triad(const est::TriadNoise& noise, est::ImuTriad triad, double period_s, double lsb,
                 TriadErrorConfig& cfg, std::vector<std::string>& notes) {
  static constexpr char kAxes[] = "xyz";
  const std::string name(est::to_string(triad));
  double log_tau_sum = 0.0;
  int tau_count = 0;
  bool any_b = false;
  for (int a = 0; a < 3; ++a) {
    const est::AxisNoise& axis = noise.axes[static_cast<std::size_t>(a)];
    const std::string axis_name = name + "." + kAxes[a];
    const double n = used(axis, NoiseTerm::kRandomWalk);
    const double rounding2 = lsb * lsb * period_s / 12.0;
    const double white2 = n * n - rounding2;
    if (n > 0.0 && white2 <= 0.0) {
      notes.push_back(axis_name + ": N = " + io::format_shortest(n) +
                      " is not above the register rounding alone (" +
                      io::format_shortest(std::sqrt(rounding2)) + "): white noise set to 0");
    }
    cfg.white_density[a] = white2 > 0.0 ? std::sqrt(white2) : 0.0;
    cfg.bias_walk_density[a] = used(axis, NoiseTerm::kRateRandomWalk);
    const double b = used(axis, NoiseTerm::kBiasInstability);
    cfg.bias_instability_sigma[a] = b * est::kBiasInstabilityFactor / kGaussMarkovPeak;
    if (b > 0.0) {
      any_b = true;
      if (std::isfinite(axis.bias_instability_tau_s)) {
        log_tau_sum += std::log(axis.bias_instability_tau_s);
        ++tau_count;
      }
    }
    for (NoiseTerm t : {NoiseTerm::kQuantization, NoiseTerm::kRateRamp}) {
      if (used(axis, t) > 0.0) {
        notes.push_back(axis_name + ": " + std::string(est::to_string(t)) + " = " +
                        io::format_shortest(used(axis, t)) +
                        " is not simulated (the sensor model has no such process)");
      }
    }
  }
  if (tau_count > 0) {
    cfg.bias_instability_tau_s = std::exp(log_tau_sum / tau_count) / kGaussMarkovPeakTau;
  } else if (any_b) {
    notes.push_back(name + ": bias instability without a plateau τ: Gauss–Markov correlation " +
                    "time kept at " + io::format_shortest(cfg.bias_instability_tau_s) + " s");
  }
}

}  // namespace

std::vector<std::string> apply_noise_model(const est::NoiseModel& model, Bno055Config& imu) {
  model.validate();
  std::vector<std::string> notes;
  const double period_s = ns_to_s(imu.imu_period_ns);
  if (std::abs(model.update_rate_hz * period_s - 1.0) > 1e-6) {
    notes.push_back("the model was identified at " + io::format_shortest(model.update_rate_hz) +
                    " Hz, the simulator samples at " + io::format_shortest(1.0 / period_s) +
                    " Hz: densities are kept, rounding is removed at the simulator's rate");
  }
  apply_triad(model.gyro, est::ImuTriad::kGyro, period_s, 1.0 / counts_per_si(SensorKind::kGyr),
              imu.gyro, notes);
  apply_triad(model.acc, est::ImuTriad::kAcc, period_s, 1.0 / counts_per_si(SensorKind::kAcc),
              imu.acc, notes);
  return notes;
}

est::ParamOverrides noise_model_overrides(const est::NoiseModel& model, const Bno055Config& base,
                                          std::vector<std::string>* notes) {
  Bno055Config imu = base;
  std::vector<std::string> n = apply_noise_model(model, imu);
  if (notes != nullptr) *notes = std::move(n);
  est::ParamOverrides out;
  for (const auto& [prefix, cfg] :
       {std::pair<std::string, const TriadErrorConfig*>{"gyro", &imu.gyro}, {"acc", &imu.acc}}) {
    out.emplace_back(prefix + ".white_density", vec_text(cfg->white_density));
    out.emplace_back(prefix + ".bias_walk_density", vec_text(cfg->bias_walk_density));
    out.emplace_back(prefix + ".bias_instability_sigma", vec_text(cfg->bias_instability_sigma));
    out.emplace_back(prefix + ".bias_instability_tau_s",
                     io::format_shortest(cfg->bias_instability_tau_s));
  }
  return out;
}

}  // namespace imurig::sim
