// Stored JSON (calibration values and qualities, analysis options, estimator parameters, noise
// models) as labelled fields with units for the report: the database keeps names with a unit
// suffix (`bias_rad_s`, `offset_uT`, `window_s`, docs/conventions.md), the report shows
// "bias [rad/s]" and, for angular quantities in radians, the same value in degrees as well.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace imurig::report {

struct Field {
  std::string label;  // "bias [rad/s]", "hard iron · offset [uT]"
  std::string value;  // "0.0012, -0.0003, 0.0007 (x, y, z)"
};

/// A key's label and unit: "bias_rad_s" → {"bias", "rad/s"}; "applied" → {"applied", ""}.
std::pair<std::string, std::string> label_and_unit(std::string_view key);

/// Every leaf of `j` (an object; nested objects prefix their keys with "outer · "), in the
/// stored order: numbers with six significant digits, integers whole (three-element arrays as
/// "x, y, z"), booleans as yes/no, null as "not computed", an empty text as "–", [[key, value], …]
/// pairs as "key = value; …", radians also in degrees. A non-object is one field labelled
/// `fallback_label`.
std::vector<Field> json_fields(const nlohmann::json& j,
                               const std::string& fallback_label = "value");

}  // namespace imurig::report
