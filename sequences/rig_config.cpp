#include "sequences/rig_config.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "sequences/mounting_toml.hpp"
#include "sequences/toml_reader.hpp"

namespace imurig::seq {
namespace {

using namespace std::string_view_literals;

constexpr std::array kTopKeys{"turntable"sv, "module"sv, "mounting"sv};
constexpr std::array kTurntableKeys{
    "port"sv,          "device"sv,         "axis"sv,      "degrees_per_microstep"sv,
    "max_speed_dps"sv, "max_accel_dps2"sv, "checksums"sv, "alerts"sv};
constexpr std::array kModuleKeys{"port"sv, "free_bytes"sv};
constexpr std::array kMountingKeys{"radius_m"sv, "orientation"sv};

class RigParser {
 public:
  explicit RigParser(std::string file) : in_(std::move(file)) {}

  RigConfig parse(std::string_view text) {
    const toml::table root = parse_toml(text, in_.file());
    in_.check_keys(root, kTopKeys, "the rig configuration's top level");
    RigConfig rig;
    rig.source_file = in_.file();
    if (const toml::node* t = root.get("turntable")) {
      parse_turntable(in_.table(*t, "'turntable'"), rig.turntable);
    }
    if (const toml::node* m = root.get("module"))
      parse_module(in_.table(*m, "'module'"), rig.module);
    if (const toml::node* m = root.get("mounting")) {
      parse_mounting(in_.table(*m, "'mounting'"), rig.mounting);
    }
    return rig;
  }

 private:
  PortUrl port(const toml::node& node, std::string_view what) const {
    const std::string text = in_.string(node, what);
    try {
      return parse_port_url(text);
    } catch (const std::invalid_argument& e) {
      in_.fail(node, fmt::format("{}: {}", what, e.what()));
    }
  }

  double positive(const toml::node& node, std::string_view what) const {
    const double v = in_.number(node, what);
    if (!std::isfinite(v) || v <= 0.0)
      in_.fail(node, fmt::format("{} = {:g} must be > 0", what, v));
    return v;
  }

  int integer_in(const toml::node& node, std::string_view what, int lo, int hi) const {
    const std::int64_t v = in_.integer(node, what);
    if (v < lo || v > hi) in_.fail(node, fmt::format("{} = {} is outside {}…{}", what, v, lo, hi));
    return static_cast<int>(v);
  }

  void parse_turntable(const toml::table& t, TurntableConfig& out) const {
    in_.check_keys(t, kTurntableKeys, "[turntable]");
    if (const toml::node* p = t.get("port")) out.port = port(*p, "'turntable.port'");
    if (const toml::node* d = t.get("device")) {
      out.device = integer_in(*d, "'turntable.device'", 1, 99);
    }
    if (const toml::node* a = t.get("axis")) out.axis = integer_in(*a, "'turntable.axis'", 1, 9);
    if (const toml::node* m = t.get("degrees_per_microstep")) {
      out.degrees_per_microstep = positive(*m, "'turntable.degrees_per_microstep'");
    }
    if (const toml::node* c = t.get("checksums")) {
      out.checksums = in_.boolean(*c, "'turntable.checksums'");
    }
    if (const toml::node* a = t.get("alerts")) out.alerts = in_.boolean(*a, "'turntable.alerts'");
    const toml::node* speed = t.get("max_speed_dps");
    const toml::node* accel = t.get("max_accel_dps2");
    if ((speed == nullptr) != (accel == nullptr)) {
      const toml::node& given = speed ? *speed : *accel;
      in_.fail(given,
               "give both turntable.max_speed_dps and turntable.max_accel_dps2, or "
               "neither (then the device's limits are read when it is connected)");
    }
    if (speed) {
      out.limits = StageLimits{positive(*speed, "'turntable.max_speed_dps'"),
                               positive(*accel, "'turntable.max_accel_dps2'")};
    }
  }

  void parse_module(const toml::table& t, ModuleConfig& out) const {
    in_.check_keys(t, kModuleKeys, "[module]");
    if (const toml::node* p = t.get("port")) out.port = port(*p, "'module.port'");
    if (const toml::node* f = t.get("free_bytes")) {
      const std::int64_t v = in_.integer(*f, "'module.free_bytes'");
      if (v < 0) in_.fail(*f, fmt::format("'module.free_bytes' = {} must be >= 0", v));
      out.free_bytes = static_cast<std::uint64_t>(v);
    }
  }

  void parse_mounting(const toml::table& t, Mounting& out) const {
    in_.check_keys(t, kMountingKeys, "[mounting]");
    if (const toml::node* r = t.get("radius_m")) {
      const double v = in_.number(*r, "'mounting.radius_m'");
      if (!std::isfinite(v) || v < 0.0 || v > kMaxRadiusM) {
        in_.fail(*r, fmt::format("'mounting.radius_m' = {:g} is outside 0…{:g} m", v, kMaxRadiusM));
      }
      out.radius_m = v;
    }
    if (const toml::node* o = t.get("orientation")) {
      out.orientation = parse_mounting_orientation(in_, *o, "'mounting.orientation'");
    }
  }

  TomlReader in_;
};

}  // namespace

RigConfig parse_rig_config_file(const std::filesystem::path& path) {
  const std::string text = read_text_file(path);
  return RigParser(path.string()).parse(text);
}

RigConfig parse_rig_config_string(std::string_view text, std::string file_name) {
  return RigParser(std::move(file_name)).parse(text);
}

ValidationOptions offline_validation_options(const RigConfig& rig) {
  ValidationOptions o;
  o.stage = rig.turntable.limits;
  if (rig.module.free_bytes) {
    ModuleBudget budget;
    budget.free_bytes = *rig.module.free_bytes;
    o.module = budget;
  }
  o.rig_mounting = rig.mounting;
  return o;
}

}  // namespace imurig::seq
