#include "rig/sim/bno055_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "estimators/sensor_noise.hpp"
#include "firmware-protocol/bno055.hpp"

namespace imurig::sim {
namespace {

namespace reg = fw::bno055;

// The data registers are int16: a range beyond 32767 counts saturates at the register.
constexpr double kInt16Max = 32767.0;

Vec3 limit_counts(const Vec3& range, double cps) {
  return (range * cps).cwiseMin(Vec3::Constant(kInt16Max));
}

bool finite_nonneg(const Vec3& v) {
  return v.allFinite() && (v.array() >= 0.0).all();
}

void validate_triad(const TriadErrorConfig& c, const std::string& name) {
  const std::string p = "Bno055Config." + name + ".";
  if (!finite_nonneg(c.white_density))
    throw std::invalid_argument(p + "white_density must be finite and >= 0");
  if (!finite_nonneg(c.bias_walk_density))
    throw std::invalid_argument(p + "bias_walk_density must be finite and >= 0");
  if (!finite_nonneg(c.bias_instability_sigma))
    throw std::invalid_argument(p + "bias_instability_sigma must be finite and >= 0");
  if (!std::isfinite(c.bias_instability_tau_s) || c.bias_instability_tau_s <= 0.0)
    throw std::invalid_argument(p + "bias_instability_tau_s must be finite and > 0");
  if (!c.turn_on_bias.allFinite()) throw std::invalid_argument(p + "turn_on_bias must be finite");
  if (!finite_nonneg(c.turn_on_bias_sigma))
    throw std::invalid_argument(p + "turn_on_bias_sigma must be finite and >= 0");
  if (!c.scale_misalignment.allFinite())
    throw std::invalid_argument(p + "scale_misalignment must be finite");
  if (!finite_nonneg(c.scale_factor_sigma))
    throw std::invalid_argument(p + "scale_factor_sigma must be finite and >= 0");
  if (!std::isfinite(c.misalignment_sigma) || c.misalignment_sigma < 0.0)
    throw std::invalid_argument(p + "misalignment_sigma must be finite and >= 0");
  if (!c.range.allFinite() || (c.range.array() <= 0.0).any())
    throw std::invalid_argument(p + "range must be finite and > 0 on every axis");
}

void validate_clock(const DeviceClock& c, const std::string& name) {
  if (!std::isfinite(c.ppm) || std::abs(c.ppm) >= 1e5)
    throw std::invalid_argument("Bno055Config." + name + ".ppm must be finite and |ppm| < 1e5");
  if (!std::isfinite(c.offset_s))
    throw std::invalid_argument("Bno055Config." + name + ".offset_s must be finite");
}

const Bno055Config& validated(const Bno055Config& c) {
  c.validate();
  return c;
}

std::array<std::int16_t, 3> to_register(const Vec3& value, double cps, const Vec3& limit) {
  return {reg::to_counts(value.x() * cps, limit.x()), reg::to_counts(value.y() * cps, limit.y()),
          reg::to_counts(value.z() * cps, limit.z())};
}

}  // namespace

std::string_view to_string(SensorKind kind) {
  switch (kind) {
    case SensorKind::kAcc:
      return "acc";
    case SensorKind::kMag:
      return "mag";
    case SensorKind::kGyr:
      return "gyr";
  }
  return "?";
}

double counts_per_si(SensorKind kind) {
  switch (kind) {
    case SensorKind::kAcc:
      return reg::kAccLsbPerMps2;
    case SensorKind::kMag:
      return reg::kMagLsbPerUt;
    case SensorKind::kGyr:
      return reg::kGyrLsbPerDps * kRadToDeg;
  }
  return 0.0;
}

void Bno055Config::validate() const {
  validate_triad(gyro, "gyro");
  validate_triad(acc, "acc");
  if (imu_period_ns <= 0) throw std::invalid_argument("Bno055Config.imu_period_ns must be > 0");
  validate_clock(module_clock, "module_clock");
  validate_clock(mag.chip_clock, "mag.chip_clock");
  if (!std::isfinite(mag.white_sigma_uT) || mag.white_sigma_uT < 0.0)
    throw std::invalid_argument("Bno055Config.mag.white_sigma_uT must be finite and >= 0");
  if (!mag.hard_iron_uT.allFinite())
    throw std::invalid_argument("Bno055Config.mag.hard_iron_uT must be finite");
  if (!mag.soft_iron.allFinite())
    throw std::invalid_argument("Bno055Config.mag.soft_iron must be finite");
  if (!mag.range_uT.allFinite() || (mag.range_uT.array() <= 0.0).any())
    throw std::invalid_argument("Bno055Config.mag.range_uT must be finite and > 0");
  if (mag.read_period_ns <= 0)
    throw std::invalid_argument("Bno055Config.mag.read_period_ns must be > 0");
  if (!std::isfinite(mag.output_rate_hz) || mag.output_rate_hz <= 0.0)
    throw std::invalid_argument("Bno055Config.mag.output_rate_hz must be finite and > 0");
  if (!std::isfinite(mag.delay_s) || mag.delay_s < 0.0)
    throw std::invalid_argument("Bno055Config.mag.delay_s must be finite and >= 0");
}

TriadErrorConfig paper_gyro_errors() {
  const NoiseDensities n = paper_noise();
  TriadErrorConfig c;
  c.white_density = n.gyro_white;
  c.bias_walk_density = n.gyro_bias_walk;
  c.range = Vec3::Constant(kGyroRangeRadS);
  return c;
}

TriadErrorConfig paper_acc_errors() {
  const NoiseDensities n = paper_noise();
  TriadErrorConfig c;
  c.white_density = n.acc_white;
  c.bias_walk_density = n.acc_bias_walk;
  c.range = Vec3::Constant(kAccRangeMps2);
  return c;
}

TriadSensor::TriadSensor(const TriadErrorConfig& config, double period_s, double cps,
                         std::uint64_t run_seed, std::uint64_t stream_base)
    : counts_per_si_(cps),
      white_gen_(derive_seed(run_seed, stream_base + stream::kWhite)),
      walk_gen_(derive_seed(run_seed, stream_base + stream::kBiasWalk)),
      markov_gen_(derive_seed(run_seed, stream_base + stream::kBiasInstability)) {
  // Per-run draws, each from its own stream, in a fixed order.
  NormalGenerator turn_on_gen(derive_seed(run_seed, stream_base + stream::kTurnOnBias));
  turn_on_bias_ =
      config.turn_on_bias + config.turn_on_bias_sigma.cwiseProduct(normal3(turn_on_gen));

  NormalGenerator scale_gen(derive_seed(run_seed, stream_base + stream::kScaleMisalignment));
  error_matrix_ = Mat3::Identity() + config.scale_misalignment;
  const Vec3 s = config.scale_factor_sigma.cwiseProduct(normal3(scale_gen));
  error_matrix_.diagonal() += s;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) {
      if (row != col)
        error_matrix_(row, col) += config.misalignment_sigma * scale_gen.standard_normal();
    }
  }

  white_sigma_ = config.white_density / std::sqrt(period_s);
  walk_step_ = config.bias_walk_density * std::sqrt(period_s);
  markov_phi_ = std::exp(-period_s / config.bias_instability_tau_s);
  markov_drive_ = config.bias_instability_sigma * std::sqrt(1.0 - markov_phi_ * markov_phi_);
  has_white_ = (white_sigma_.array() != 0.0).any();
  has_walk_ = (walk_step_.array() != 0.0).any();
  has_markov_ = (config.bias_instability_sigma.array() != 0.0).any();
  // The Gauss–Markov process starts in its stationary distribution.
  if (has_markov_) markov_ = config.bias_instability_sigma.cwiseProduct(normal3(markov_gen_));
  limit_counts_ = limit_counts(config.range, cps);
}

std::array<std::int16_t, 3> TriadSensor::sample(const Vec3& truth) {
  Vec3 y = error_matrix_ * truth + bias();
  if (has_white_) y += white_sigma_.cwiseProduct(normal3(white_gen_));
  if (has_walk_) walk_ += walk_step_.cwiseProduct(normal3(walk_gen_));
  if (has_markov_)
    markov_ = markov_phi_ * markov_ + markov_drive_.cwiseProduct(normal3(markov_gen_));
  return to_register(y, counts_per_si_, limit_counts_);
}

Bno055Model::Bno055Model(const Bno055Config& config, std::uint64_t run_seed)
    : config_(validated(config)),
      gyro_(config.gyro, ns_to_s(config.imu_period_ns), counts_per_si(SensorKind::kGyr), run_seed,
            stream::kGyroBase),
      acc_(config.acc, ns_to_s(config.imu_period_ns), counts_per_si(SensorKind::kAcc), run_seed,
           stream::kAccBase),
      mag_white_gen_(derive_seed(run_seed, stream::kMagBase + stream::kWhite)),
      mag_limit_counts_(limit_counts(config.mag.range_uT, counts_per_si(SensorKind::kMag))) {}

Bno055Model::MagPoll Bno055Model::poll_mag(std::int64_t read_module_ns) {
  const MagnetometerConfig& m = config_.mag;
  const double read_world_s = config_.module_clock.world_s_at(read_module_ns);
  if (m.timing == MagTiming::kIdeal) return MagPoll{true, read_world_s - m.delay_s};
  // The chip publishes sample j at chip time j / ODR; a read returns the newest published one.
  const double chip_s = m.chip_clock.local_s(read_world_s);
  if (chip_s < 0.0) return MagPoll{};
  const auto index = static_cast<std::int64_t>(std::floor(chip_s * m.output_rate_hz));
  if (index == last_mag_index_) return MagPoll{};
  last_mag_index_ = index;
  const double published_world_s =
      m.chip_clock.world_s(static_cast<double>(index) / m.output_rate_hz);
  return MagPoll{true, published_world_s - m.delay_s};
}

std::array<std::int16_t, 3> Bno055Model::sample_mag(const Vec3& field_b_uT) {
  const MagnetometerConfig& m = config_.mag;
  Vec3 y = m.soft_iron * field_b_uT + m.hard_iron_uT;
  if (m.white_sigma_uT != 0.0) {
    const double x = mag_white_gen_.standard_normal();
    const double yy = mag_white_gen_.standard_normal();
    const double z = mag_white_gen_.standard_normal();
    y += m.white_sigma_uT * Vec3(x, yy, z);
  }
  return to_register(y, counts_per_si(SensorKind::kMag), mag_limit_counts_);
}

ImuRecording decode_registers(std::span<const RegisterSample> samples) {
  ImuRecording rec;
  std::size_t n_gyr = 0, n_acc = 0, n_mag = 0;
  for (const RegisterSample& s : samples) {
    n_gyr += s.sensor == SensorKind::kGyr;
    n_acc += s.sensor == SensorKind::kAcc;
    n_mag += s.sensor == SensorKind::kMag;
  }
  rec.gyr.reserve(n_gyr);
  rec.acc.reserve(n_acc);
  rec.mag.reserve(n_mag);
  for (const RegisterSample& s : samples) {
    const Vec3 c(static_cast<double>(s.counts[0]), static_cast<double>(s.counts[1]),
                 static_cast<double>(s.counts[2]));
    switch (s.sensor) {
      case SensorKind::kGyr:
        rec.gyr.push_back({s.t_ns, c / reg::kGyrLsbPerDps * kDegToRad});
        break;
      case SensorKind::kAcc:
        rec.acc.push_back({s.t_ns, c / reg::kAccLsbPerMps2});
        break;
      case SensorKind::kMag:
        rec.mag.push_back({s.t_ns, c / reg::kMagLsbPerUt});
        break;
    }
  }
  return rec;
}

}  // namespace imurig::sim
