#include "rig/report/json_fields.hpp"

#include <array>
#include <cmath>

#include <fmt/format.h>

#include "estimators/types.hpp"

namespace imurig::report {
namespace {

struct UnitSuffix {
  std::string_view suffix;
  std::string_view unit;
  double to_degrees;  // factor to the degree form shown beside, 0: none
};

// Longest suffixes first: "_rad_s2" before "_rad_s" before "_s".
constexpr std::array<UnitSuffix, 14> kSuffixes = {{
    {"_rad_s2", "rad/s²", kRadToDeg},
    {"_rad_s", "rad/s", kRadToDeg},
    {"_rad_sqrt_s", "rad/√s", kRadToDeg},
    {"_mps2", "m/s²", 0.0},
    {"_dps2", "°/s²", 0.0},
    {"_dps", "°/s", 0.0},
    {"_deg", "°", 0.0},
    {"_rad", "rad", kRadToDeg},
    {"_uT", "µT", 0.0},
    {"_ms", "ms", 0.0},
    {"_ns", "ns", 0.0},
    {"_hz", "Hz", 0.0},
    {"_Hz", "Hz", 0.0},
    {"_s", "s", 0.0},
}};

const UnitSuffix* suffix_of(std::string_view key) {
  for (const UnitSuffix& u : kSuffixes) {
    if (key.size() > u.suffix.size() && key.substr(key.size() - u.suffix.size()) == u.suffix) {
      return &u;
    }
  }
  return nullptr;
}

std::string words(std::string_view key) {
  std::string out(key);
  for (char& c : out) {
    if (c == '_') c = ' ';
  }
  return out;
}

std::string number_text(const nlohmann::json& v, double scale) {
  if (v.is_null()) return "not computed";
  if (v.is_string()) return v.get<std::string>().empty() ? "–" : v.get<std::string>();
  if (!v.is_number()) return v.dump();
  if (v.is_number_integer() && scale == 1.0) return v.dump();  // counts, seeds: every digit
  const double x = v.get<double>() * scale;
  // Six significant digits: a person reads 0.0130645 °/s, not the 17 digits of round-trip
  // form; the database keeps every digit.
  return std::isfinite(x) ? fmt::format("{:.6g}", x) : "not finite";
}

bool all_numbers(const nlohmann::json& a) {
  for (const nlohmann::json& v : a) {
    if (!v.is_number() && !v.is_null()) return false;
  }
  return true;
}

bool key_value_pairs(const nlohmann::json& a) {
  for (const nlohmann::json& v : a) {
    if (!v.is_array() || v.size() != 2 || !v[0].is_string()) return false;
  }
  return true;
}

// A value in one unit (scale 1) or converted (scale kRadToDeg).
std::string value_text(const nlohmann::json& v, double scale) {
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_array() && all_numbers(v)) {
    if (v.empty()) return "none";
    std::string out;
    for (const nlohmann::json& x : v) out += (out.empty() ? "" : ", ") + number_text(x, scale);
    return v.size() == 3 ? out + " (x, y, z)" : out;
  }
  if (v.is_array() && key_value_pairs(v)) {
    std::string out;
    for (const nlohmann::json& p : v) {
      out += (out.empty() ? "" : "; ") + p[0].get<std::string>() + " = " + number_text(p[1], 1.0);
    }
    return out;
  }
  return number_text(v, scale);
}

void flatten(const nlohmann::json& j, const std::string& prefix, std::vector<Field>& out) {
  for (const auto& [key, v] : j.items()) {
    if (v.is_object()) {
      flatten(v, prefix + words(key) + " · ", out);
      continue;
    }
    const auto [label, unit] = label_and_unit(key);
    const std::string name = prefix + label;
    out.push_back({unit.empty() ? name : name + " [" + unit + "]", value_text(v, 1.0)});
    const UnitSuffix* u = suffix_of(key);
    const bool numeric = v.is_number() || (v.is_array() && !v.empty() && all_numbers(v));
    if (u != nullptr && u->to_degrees != 0.0 && numeric) {
      std::string deg_unit(u->unit);
      deg_unit.replace(0, 3, "°");
      out.push_back({name + " [" + deg_unit + "]", value_text(v, u->to_degrees)});
    }
  }
}

}  // namespace

std::pair<std::string, std::string> label_and_unit(std::string_view key) {
  if (const UnitSuffix* u = suffix_of(key)) {
    return {words(key.substr(0, key.size() - u->suffix.size())), std::string(u->unit)};
  }
  return {words(key), ""};
}

std::vector<Field> json_fields(const nlohmann::json& j, const std::string& fallback_label) {
  std::vector<Field> out;
  if (j.is_object()) {
    flatten(j, "", out);
  } else if (!j.is_null()) {
    out.push_back({fallback_label, value_text(j, 1.0)});
  }
  return out;
}

}  // namespace imurig::report
