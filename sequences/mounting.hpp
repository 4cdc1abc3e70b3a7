// How the module sits on the turntable: distance of the sensor from the axis and the rotation of
// the sensor frame in the table frame (docs/simulation.md, "The world"; the simulator's WorldConfig
// holds the same as radius_m and q_table_sensor, rig/sim/turntable_world.hpp).
#pragma once

#include <optional>
#include <span>
#include <string_view>

#include "estimators/types.hpp"

namespace imurig::seq {

/// ZYX Euler angles of the sensor frame relative to the table frame, degrees (file units):
/// q_table_sensor = Rz(yaw)·Ry(pitch)·Rx(roll). The default is "chip-up": the BNO055 lying face
/// up, x radially outward, which is a 180° roll (sensor z up, table z down).
struct MountingOrientation {
  double roll_deg = 180.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;

  friend bool operator==(const MountingOrientation&, const MountingOrientation&) = default;
};

struct Mounting {
  double radius_m = 0.10;  // sensor distance from the axis (not in the paper: our assumption)
  MountingOrientation orientation;

  friend bool operator==(const Mounting&, const Mounting&) = default;
};

/// Named orientations: "chip-up" (roll 180°) and "chip-down" (identity).
std::optional<MountingOrientation> named_orientation(std::string_view name);
std::span<const std::string_view> orientation_names();

/// q_table_sensor of the orientation (SI at this edge: degrees converted once, here).
Quat q_table_sensor(const MountingOrientation& orientation);

}  // namespace imurig::seq
