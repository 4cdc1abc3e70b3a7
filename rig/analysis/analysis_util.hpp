// Small helpers shared by the analysis stages' implementation files.
#pragma once

#include <chrono>
#include <nlohmann/json.hpp>

#include "estimators/types.hpp"

namespace imurig::analysis {

/// Wall seconds since `start`, for the per-stage timings of a pipeline run.
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// A vector as a JSON array [x, y, z] (calibration and option records).
inline nlohmann::json vec_json(const Vec3& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

}  // namespace imurig::analysis
