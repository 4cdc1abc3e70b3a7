// rig.toml and port URLs: the example parses, errors name file, line and column.
#include <gtest/gtest.h>

#include <string>

#include "sequences/rig_config.hpp"
#include "tests/sequences/sequence_test_support.hpp"

namespace imurig::seq {
namespace {

using test::find_pos;
using test::shipped;

ParseError rig_error_of(const std::string& text) {
  try {
    parse_rig_config_string(text, "rig.toml");
  } catch (const ParseError& e) {
    return e;
  }
  ADD_FAILURE() << "no ParseError for:\n" << text;
  return ParseError("", {}, "");
}

TEST(RigConfig, ChecksumsAndAlertsAreOptionalSwitches) {
  const RigConfig none = parse_rig_config_string("[turntable]\ndevice = 1\n", "rig.toml");
  EXPECT_FALSE(none.turntable.checksums.has_value());
  EXPECT_FALSE(none.turntable.alerts.has_value());
  const RigConfig off =
      parse_rig_config_string("[turntable]\nchecksums = false\nalerts = false\n", "rig.toml");
  EXPECT_EQ(off.turntable.checksums, std::optional<bool>(false));
  EXPECT_EQ(off.turntable.alerts, std::optional<bool>(false));
  const ParseError e = rig_error_of("[turntable]\nalerts = 1\n");
  EXPECT_NE(std::string(e.what()).find("turntable.alerts"), std::string::npos) << e.what();
}

TEST(RigConfig, ExampleParses) {
  const RigConfig rig = parse_rig_config_file(shipped("rig.example.toml"));
  ASSERT_TRUE(rig.turntable.port.has_value());
  EXPECT_EQ(rig.turntable.port->kind, PortUrl::Kind::kSerial);
  EXPECT_EQ(rig.turntable.port->path, "/dev/ttyUSB0");
  EXPECT_EQ(rig.turntable.port->baud, 115200u);
  EXPECT_EQ(rig.turntable.device, 1);
  EXPECT_EQ(rig.turntable.degrees_per_microstep, kDefaultDegreesPerMicrostep);
  ASSERT_TRUE(rig.turntable.limits.has_value());
  EXPECT_EQ(rig.turntable.limits->max_speed_dps, 720.0);
  EXPECT_EQ(rig.turntable.limits->max_accel_dps2, 1000.0);
  ASSERT_TRUE(rig.module.port.has_value());
  EXPECT_EQ(rig.module.port->kind, PortUrl::Kind::kUsb);
  EXPECT_EQ(rig.module.port->vid, 0x2341);
  EXPECT_EQ(rig.module.port->pid, 0x003e);
  EXPECT_EQ(rig.module.free_bytes, 1'000'000'000u);
  EXPECT_EQ(rig.mounting, Mounting{});
  EXPECT_TRUE(rig.has_hardware());

  const ValidationOptions o = offline_validation_options(rig);
  ASSERT_TRUE(o.stage && o.module && o.rig_mounting);
  EXPECT_EQ(o.module->free_bytes, 1'000'000'000u);
}

TEST(RigConfig, DefaultsAndEmptyFile) {
  const RigConfig rig = parse_rig_config_string("", "rig.toml");
  EXPECT_FALSE(rig.has_hardware());
  EXPECT_FALSE(rig.turntable.limits.has_value());
  EXPECT_EQ(rig.turntable.degrees_per_microstep, 0.000234375);
  EXPECT_EQ(rig.mounting.radius_m, 0.10);
  EXPECT_EQ(rig.mounting.orientation.roll_deg, 180.0);  // chip up

  const RigConfig custom = parse_rig_config_string(
      "[turntable]\nport = \"sim:\"\n[mounting]\nradius_m = 0.05\norientation = { yaw_deg = 90 "
      "}\n",
      "rig.toml");
  EXPECT_EQ(custom.turntable.port->kind, PortUrl::Kind::kSim);
  EXPECT_EQ(custom.mounting.radius_m, 0.05);
  EXPECT_EQ(custom.mounting.orientation, (MountingOrientation{0.0, 0.0, 90.0}));
}

TEST(RigConfig, ErrorsNameThePlace) {
  std::string text = "[turntable]\nmax_speed = 720\n";
  ParseError e = rig_error_of(text);
  EXPECT_EQ(e.pos(), find_pos(text, "max_speed"));
  EXPECT_NE(e.message().find("unknown key 'max_speed' in [turntable] (did you mean "
                             "'max_speed_dps'?)"),
            std::string::npos)
      << e.message();
  EXPECT_EQ(std::string(e.what()).rfind("rig.toml:2:1: ", 0), 0u) << e.what();

  text = "[turntable]\nport = \"serial:///dev/ttyACM0?baud=1200\"\n";
  e = rig_error_of(text);
  EXPECT_EQ(e.pos(), find_pos(text, "\"serial"));
  EXPECT_NE(e.message().find("1200 baud is refused"), std::string::npos) << e.message();

  e = rig_error_of("[turntable]\nmax_speed_dps = 720\n");
  EXPECT_NE(e.message().find("give both"), std::string::npos);
  e = rig_error_of("[turntable]\ndegrees_per_microstep = 0\n");
  EXPECT_NE(e.message().find("must be > 0"), std::string::npos);
  e = rig_error_of("[turntable]\ndevice = 100\n");
  EXPECT_NE(e.message().find("outside 1…99"), std::string::npos);
  e = rig_error_of("[module]\nport = 5\n");
  EXPECT_NE(e.message().find("'module.port' must be a string, not an integer"), std::string::npos);
  e = rig_error_of("[mounting]\norientation = \"upside\"\n");
  EXPECT_NE(e.message().find("unknown mounting orientation 'upside'"), std::string::npos);
  e = rig_error_of("[turntable\n");
  EXPECT_NE(e.message().find("invalid TOML"), std::string::npos);
  EXPECT_EQ(e.pos().line, 1u);
  e = rig_error_of("[modul]\n");
  EXPECT_NE(e.message().find("did you mean 'module'?"), std::string::npos);
}

TEST(PortUrl, Forms) {
  PortUrl u = parse_port_url("serial:///dev/ttyACM0?baud=230400");
  EXPECT_EQ(u.kind, PortUrl::Kind::kSerial);
  EXPECT_EQ(u.path, "/dev/ttyACM0");
  EXPECT_EQ(u.baud, 230400u);
  EXPECT_EQ(parse_port_url("serial:///dev/pts/7").baud, 115200u);
  u = parse_port_url("sim:");
  EXPECT_EQ(u.kind, PortUrl::Kind::kSim);
  EXPECT_EQ(u.sim_name, "");
  EXPECT_EQ(parse_port_url("sim:module").sim_name, "module");
  u = parse_port_url("usb:2a03:3E?serial=8543");
  EXPECT_EQ(u.kind, PortUrl::Kind::kUsb);
  EXPECT_EQ(u.vid, 0x2a03);
  EXPECT_EQ(u.pid, 0x003e);
  EXPECT_EQ(u.serial_number, "8543");

  EXPECT_THROW(parse_port_url("serial://"), std::invalid_argument);
  EXPECT_THROW(parse_port_url("serial:///dev/x?baud=fast"), std::invalid_argument);
  EXPECT_THROW(parse_port_url("usb:2341"), std::invalid_argument);
  EXPECT_THROW(parse_port_url("usb:23410:1"), std::invalid_argument);
  EXPECT_THROW(parse_port_url("/dev/ttyACM0"), std::invalid_argument);
  EXPECT_THROW(parse_port_url("sim:Bad Name"), std::invalid_argument);
  try {
    parse_port_url("serial:///dev/x?bud=9600");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'baud'?"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace imurig::seq
