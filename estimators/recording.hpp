// An IMU recording in SI units, sensor frame: each sensor keeps its own timestamps
// (int64 ns on the clock that produced them). Never resampled onto a common grid.
#pragma once

#include <cstdint>
#include <vector>

#include "estimators/types.hpp"

namespace imurig {

struct TriadSample {
  std::int64_t t_ns = 0;
  Vec3 v = Vec3::Zero();
};

struct ImuRecording {
  std::vector<TriadSample> gyr;  // rad/s
  std::vector<TriadSample> acc;  // m/s², specific force
  std::vector<TriadSample> mag;  // µT

  bool has_magnetometer() const { return !mag.empty(); }
};

inline double ns_to_s(std::int64_t t_ns) {
  return static_cast<double>(t_ns) * 1e-9;
}
inline std::int64_t s_to_ns(double t_s) {
  return static_cast<std::int64_t>(t_s * 1e9 + (t_s >= 0 ? 0.5 : -0.5));
}

}  // namespace imurig
