// The turntable section of the rig configuration file: defaults, every key, errors naming the
// file, line and key.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "rig/devices/turntable/turntable_config.hpp"

namespace imurig::rig::zaber {
namespace {

std::string config_error_of(const std::string& text) {
  try {
    (void)parse_turntable_config(text, "rig.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(TurntableConfig, MissingKeysKeepTheDocumentedDefaults) {
  const auto c = parse_turntable_config("turntable: {}\n", "rig.yaml");
  EXPECT_TRUE(c.port.empty());
  EXPECT_EQ(c.driver.degrees_per_microstep, kDefaultDegreesPerMicrostep);
  EXPECT_EQ(c.driver.resolution, kDefaultResolution);
  EXPECT_EQ(c.driver.device, 1);
  EXPECT_TRUE(c.driver.checksums);
}

TEST(TurntableConfig, ReadsEveryKey) {
  const auto c = parse_turntable_config(R"(turntable:
  port: serial:///dev/ttyUSB0?baud=115200
  device: 2
  axis: 1
  degrees_per_microstep: 0.00046875
  resolution: 32
  position_cycle_microsteps: 768000
  max_rate_dps: 270
  max_accel_dps2: 540
  reply_timeout_ms: 150
  max_attempts: 4
  checksums: true
  alerts: false
  require_home: true
)",
                                        "rig.yaml");
  EXPECT_EQ(c.port, "serial:///dev/ttyUSB0?baud=115200");
  EXPECT_EQ(c.driver.device, 2);
  EXPECT_EQ(c.driver.degrees_per_microstep, 0.00046875);
  EXPECT_EQ(c.driver.resolution, 32);
  EXPECT_EQ(c.driver.position_cycle_microsteps, 768000);
  EXPECT_EQ(c.driver.max_rate_dps, 270.0);
  EXPECT_EQ(c.driver.max_accel_dps2, 540.0);
  EXPECT_EQ(c.driver.reply_timeout, std::chrono::milliseconds(150));
  EXPECT_EQ(c.driver.max_attempts, 4);
  EXPECT_FALSE(c.driver.alerts);
  EXPECT_TRUE(c.driver.require_home);
}

TEST(TurntableConfig, ErrorsNameTheFileLineAndKey) {
  EXPECT_NE(config_error_of("turntable:\n  device: 1\n  speed: 3\n")
                .find("rig.yaml:3: turntable.speed: "
                      "unknown key"),
            std::string::npos);
  EXPECT_NE(config_error_of("turntable:\n  resolution: many\n")
                .find("rig.yaml:2: turntable.resolution: expected an integer"),
            std::string::npos);
  EXPECT_NE(
      config_error_of("turntable:\n  degrees_per_microstep: -1\n").find("degrees_per_microstep"),
      std::string::npos);
  EXPECT_NE(config_error_of("module: {}\n").find("no 'turntable:' section"), std::string::npos);
  EXPECT_NE(config_error_of("turntable: [1, 2\n").find("rig.yaml:"), std::string::npos);
}

}  // namespace
}  // namespace imurig::rig::zaber
