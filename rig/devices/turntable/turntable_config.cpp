#include "rig/devices/turntable/turntable_config.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace imurig::rig::zaber {
namespace {

[[noreturn]] void fail(const std::string& origin, const YAML::Node& node, const std::string& key,
                       const std::string& why) {
  const int line = node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  throw std::invalid_argument(origin + ":" + std::to_string(line) + ": turntable." + key + ": " +
                              why);
}

template <typename T>
T as(const std::string& origin, const YAML::Node& node, const std::string& key, const char* what) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    fail(origin, node, key, std::string("expected ") + what);
  }
}

}  // namespace

TurntableConfig parse_turntable_config(std::string_view text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(origin + ":" + std::to_string(e.mark.line + 1) +
                                ": not valid YAML: " + e.msg);
  }
  TurntableConfig c;
  if (!root.IsMap() || !root["turntable"]) {
    throw std::invalid_argument(origin + ": no 'turntable:' section");
  }
  const YAML::Node t = root["turntable"];
  if (!t.IsMap()) fail(origin, t, "", "expected a mapping of keys");
  DriverConfig& d = c.driver;
  for (const auto& kv : t) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (key == "port") {
      c.port = as<std::string>(origin, v, key, "a connection string");
    } else if (key == "device") {
      d.device = as<int>(origin, v, key, "an integer");
    } else if (key == "axis") {
      d.axis = as<int>(origin, v, key, "an integer");
    } else if (key == "degrees_per_microstep") {
      d.degrees_per_microstep = as<double>(origin, v, key, "a number");
    } else if (key == "resolution") {
      d.resolution = as<int>(origin, v, key, "an integer");
    } else if (key == "position_cycle_microsteps") {
      d.position_cycle_microsteps = as<std::int64_t>(origin, v, key, "an integer");
    } else if (key == "max_rate_dps") {
      d.max_rate_dps = as<double>(origin, v, key, "a number");
    } else if (key == "max_accel_dps2") {
      d.max_accel_dps2 = as<double>(origin, v, key, "a number");
    } else if (key == "reply_timeout_ms") {
      const double ms = as<double>(origin, v, key, "a number");
      if (!(ms > 0.0) || ms > 60000.0) fail(origin, v, key, "must be in (0, 60000]");
      d.reply_timeout = std::chrono::microseconds(static_cast<std::int64_t>(ms * 1000.0));
    } else if (key == "max_attempts") {
      d.max_attempts = as<int>(origin, v, key, "an integer");
    } else if (key == "checksums") {
      d.checksums = as<bool>(origin, v, key, "true or false");
    } else if (key == "alerts") {
      d.alerts = as<bool>(origin, v, key, "true or false");
    } else if (key == "require_home") {
      d.require_home = as<bool>(origin, v, key, "true or false");
    } else {
      fail(origin, kv.first, key,
           "unknown key (known: port, device, axis, degrees_per_microstep, resolution, "
           "position_cycle_microsteps, max_rate_dps, max_accel_dps2, reply_timeout_ms, "
           "max_attempts, checksums, alerts, require_home)");
    }
  }
  try {
    d.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(origin + ": " + e.what());
  }
  return c;
}

TurntableConfig load_turntable_config(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot open the rig configuration");
  std::stringstream text;
  text << in.rdbuf();
  return parse_turntable_config(text.str(), file.string());
}

}  // namespace imurig::rig::zaber
