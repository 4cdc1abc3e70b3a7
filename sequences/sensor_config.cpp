#include "sequences/sensor_config.hpp"

namespace imurig::seq {
namespace {

constexpr std::array<std::string_view, 7> kModeNames{"AMG",     "ACCGYRO", "ACCMAG",  "MAGGYRO",
                                                     "ACCONLY", "MAGONLY", "GYROONLY"};

}  // namespace

std::string_view to_string(SensorMode mode) {
  return kModeNames.at(static_cast<std::size_t>(mode));
}

std::optional<SensorMode> parse_sensor_mode(std::string_view name) {
  // Case-insensitive: "amg" is as clear as the datasheet's "AMG".
  const auto same = [](std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const char c = a[i] >= 'a' && a[i] <= 'z' ? static_cast<char>(a[i] - 'a' + 'A') : a[i];
      if (c != b[i]) return false;
    }
    return true;
  };
  for (std::size_t i = 0; i < kModeNames.size(); ++i) {
    if (same(name, kModeNames[i])) return static_cast<SensorMode>(i);
  }
  return std::nullopt;
}

std::span<const std::string_view> sensor_mode_names() {
  return kModeNames;
}

bool has_gyro(SensorMode mode) {
  return mode == SensorMode::kAmg || mode == SensorMode::kAccGyro || mode == SensorMode::kMagGyro ||
         mode == SensorMode::kGyroOnly;
}

bool has_acc(SensorMode mode) {
  return mode == SensorMode::kAmg || mode == SensorMode::kAccGyro || mode == SensorMode::kAccMag ||
         mode == SensorMode::kAccOnly;
}

bool has_mag(SensorMode mode) {
  return mode == SensorMode::kAmg || mode == SensorMode::kAccMag || mode == SensorMode::kMagGyro ||
         mode == SensorMode::kMagOnly;
}

}  // namespace imurig::seq
