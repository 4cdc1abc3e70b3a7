#include "sequences/mounting.hpp"

#include <array>

#include "estimators/quaternion.hpp"

namespace imurig::seq {
namespace {

constexpr std::array<std::string_view, 2> kNames{"chip-up", "chip-down"};

}  // namespace

std::optional<MountingOrientation> named_orientation(std::string_view name) {
  if (name == "chip-up") return MountingOrientation{180.0, 0.0, 0.0};
  if (name == "chip-down") return MountingOrientation{0.0, 0.0, 0.0};
  return std::nullopt;
}

std::span<const std::string_view> orientation_names() {
  return kNames;
}

Quat q_table_sensor(const MountingOrientation& o) {
  return from_euler_zyx(o.yaw_deg * kDegToRad, o.pitch_deg * kDegToRad, o.roll_deg * kDegToRad);
}

}  // namespace imurig::seq
