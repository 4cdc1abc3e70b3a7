#include "rig/sim/static_record.hpp"

#include <array>
#include <cmath>
#include <span>
#include <stdexcept>
#include <vector>

#include "rig/sim/bno055_model.hpp"
#include "rig/sim/table_profile.hpp"
#include "rig/sim/turntable_world.hpp"

namespace imurig::sim {
namespace {

// Registers are decoded in chunks through decode_registers, the one scaling path of every
// simulated recording, so a static record converts counts exactly as simulate_run does.
class ChunkDecoder {
 public:
  explicit ChunkDecoder(ImuRecording& out) : out_(out) { buffer_.reserve(kChunk); }

  void push(const RegisterSample& s) {
    buffer_.push_back(s);
    if (buffer_.size() == kChunk) flush();
  }

  void flush() {
    const ImuRecording part = decode_registers(buffer_);
    out_.gyr.insert(out_.gyr.end(), part.gyr.begin(), part.gyr.end());
    out_.acc.insert(out_.acc.end(), part.acc.begin(), part.acc.end());
    out_.mag.insert(out_.mag.end(), part.mag.begin(), part.mag.end());
    buffer_.clear();
  }

 private:
  static constexpr std::size_t kChunk = 8192;
  ImuRecording& out_;
  std::vector<RegisterSample> buffer_;
};

}  // namespace

ImuRecording simulate_static_record(const SimConfig& config, double duration_s,
                                    std::uint64_t seed) {
  if (!std::isfinite(duration_s) || duration_s <= 0.0 || duration_s > 1e6) {
    throw std::invalid_argument("static record: duration must be finite, > 0 and <= 1e6 s");
  }
  const ScriptedProfile rest({ProfilePhase::rest(duration_s)});
  const TurntableWorld world(config.world, rest);
  // At rest the world does not change: one state serves every sample.
  const WorldState w = world.state(0.0);
  Bno055Model model(config.imu, seed);

  const std::int64_t record_ns = s_to_ns(duration_s);
  const std::int64_t imu_period = config.imu.imu_period_ns;
  const auto n_imu = static_cast<std::size_t>((record_ns + imu_period - 1) / imu_period);
  ImuRecording rec;
  rec.gyr.reserve(n_imu);
  rec.acc.reserve(n_imu);
  ChunkDecoder decoder(rec);
  for (std::size_t k = 0; k < n_imu; ++k) {
    const std::int64_t t_ns = static_cast<std::int64_t>(k) * imu_period;
    decoder.push({t_ns, SensorKind::kAcc, model.sample_acc(w.specific_force_b)});
    decoder.push({t_ns, SensorKind::kGyr, model.sample_gyro(w.omega_b)});
  }
  if (config.imu.mag.enabled) {
    const std::int64_t mag_period = config.imu.mag.read_period_ns;
    rec.mag.reserve(static_cast<std::size_t>((record_ns + mag_period - 1) / mag_period));
    for (std::int64_t t_ns = 0; t_ns < record_ns; t_ns += mag_period) {
      if (!model.poll_mag(t_ns).fresh) continue;
      decoder.push({t_ns, SensorKind::kMag, model.sample_mag(w.field_b_uT)});
    }
  }
  decoder.flush();
  return rec;
}

}  // namespace imurig::sim
