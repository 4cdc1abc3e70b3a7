// Runs the installed ESKF on ten seconds of a sensor lying still, tilted 30° about x, and checks
// that the estimate found the tilt: exit 0 and "tilt_deg=…" when it did, 1 otherwise.
#include <cmath>
#include <cstdio>

#include "estimators/initialisation.hpp"
#include "estimators/metrics.hpp"
#include "estimators/registry.hpp"
#include "estimators/replay.hpp"

int main() {
  using imurig::Vec3;
  const double tilt_rad = 30.0 * imurig::kDegToRad;
  // Specific force at rest, body frame: R_wbᵀ·(0, 0, −g) for a sensor rolled by +30° (NED world).
  const Vec3 acc(0.0, -imurig::kStandardGravity * std::sin(tilt_rad),
                 -imurig::kStandardGravity * std::cos(tilt_rad));
  imurig::ImuRecording recording;
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t t_ns = std::int64_t{10'000'000} * i;  // 100 Hz
    recording.gyr.push_back({t_ns, Vec3::Zero()});
    recording.acc.push_back({t_ns, acc});
  }
  auto estimator = imurig::est::make_estimator("eskf");
  estimator->reset(imurig::Quat::Identity(), Vec3::Zero());
  const auto estimates = imurig::est::replay(recording, *estimator);
  const imurig::Quat truth(Eigen::AngleAxisd(tilt_rad, Vec3::UnitX()));
  const auto error = imurig::est::attitude_error_angles(truth, estimates.back().q_wb);
  const double inclination_deg = error.inclination_rad * imurig::kRadToDeg;
  std::printf("samples=%zu inclination_error_deg=%.4f\n", estimates.size(), inclination_deg);
  return inclination_deg < 1.0 ? 0 : 1;
}
