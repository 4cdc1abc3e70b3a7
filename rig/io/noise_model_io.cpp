#include "rig/io/noise_model_io.hpp"
#include "rig/io/text_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "rig/io/float_format.hpp"

namespace imurig::io {
namespace {

namespace fs = std::filesystem;
using est::ImuTriad;
using est::NoiseModel;
using est::NoiseTerm;
using est::TermStatus;
using est::TermValue;
using Json = nlohmann::ordered_json;

constexpr std::array<const char*, 3> kAxisNames = {"x", "y", "z"};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- Kalibr ------------------------------------------------------------------------------

// The largest axis of a term, as Kalibr has one value per sensor.
double kalibr_value(const est::TriadNoise& triad, NoiseTerm term) {
  return triad.values(term).maxCoeff();
}

std::string yaml_line(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? std::string() : std::to_string(mark.line + 1) + ":";
}

double yaml_number(const YAML::Node& root, const char* key, std::string_view source) {
  const YAML::Node node = root[key];
  if (!node) {
    throw std::runtime_error(std::string(source) + ": missing key '" + key +
                             "' (Kalibr IMU noise file)");
  }
  const std::string where = std::string(source) + ":" + yaml_line(node) + " " + key + ": ";
  if (!node.IsScalar()) throw std::runtime_error(where + "expected a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw std::runtime_error(where + "'" + node.Scalar() + "' is not a number");
  }
  if (!(std::isfinite(v) && v >= 0.0)) {
    throw std::runtime_error(where + "'" + node.Scalar() + "' must be a finite number >= 0");
  }
  return v;
}

// ---- JSON ----------------------------------------------------------------------------------

Json number_or_null(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

Json term_json(ImuTriad triad, NoiseTerm term, const TermValue& v) {
  const est::ConventionalUnit conv = est::conventional_unit(triad, term);
  Json j;
  j["status"] = std::string(est::to_string(v.status));
  j["si"] = {{"value", v.value},
             {"lower", number_or_null(v.lower)},
             {"upper", number_or_null(v.upper)},
             {"unit", std::string(est::si_unit(triad, term))}};
  j["ieee952"] = {{"value", v.value * conv.factor},
                  {"lower", number_or_null(v.lower * conv.factor)},
                  {"upper", number_or_null(v.upper * conv.factor)},
                  {"unit", std::string(conv.unit)}};
  if (std::isfinite(v.window_lower_s) && std::isfinite(v.window_upper_s)) {
    j["window_s"] = {v.window_lower_s, v.window_upper_s};
  } else {
    j["window_s"] = nullptr;
  }
  return j;
}

class JsonReader {
 public:
  explicit JsonReader(std::string_view source) : source_(source) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw std::runtime_error(std::string(source_) + ": " + path + ": " + what);
  }

  const Json& member(const Json& object, const std::string& key, const std::string& path) const {
    if (!object.is_object()) fail(path, "expected an object");
    const auto it = object.find(key);
    if (it == object.end()) fail(path.empty() ? key : path + "." + key, "missing");
    return *it;
  }

  double number(const Json& v, const std::string& path, bool nullable) const {
    if (v.is_null() && nullable) return kNaN;
    if (!v.is_number()) fail(path, nullable ? "expected a number or null" : "expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(path, "must be finite");
    return d;
  }

  TermStatus status(const Json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, "expected a string");
    const std::string s = v.get<std::string>();
    for (TermStatus t : {TermStatus::kIdentified, TermStatus::kUpperBound, TermStatus::kDisabled,
                         TermStatus::kGiven}) {
      if (s == est::to_string(t)) return t;
    }
    fail(path, "'" + s + "' is not one of identified, upper_bound, disabled, given");
  }

 private:
  std::string_view source_;
};

}  // namespace

std::string format_kalibr_yaml(const NoiseModel& model, std::string_view rostopic) {
  model.validate();
  YAML::Emitter out;
  out << YAML::Comment(
             "IMU noise model in the Kalibr format, written by imurig (rig allan).\n"
             "noise_density = N, the white-noise density (Allan slope -1/2, read at tau = 1 s);\n"
             "random_walk = K, the rate random walk (slope +1/2, read at tau = 3 s).\n"
             "Densities, not per-sample sigmas: sigma_d = noise_density * sqrt(update_rate),\n"
             "sigma_bd = random_walk / sqrt(update_rate). The largest of the three axes; every\n"
             "term per axis, with intervals, is in noise.json.")
      << YAML::Newline;
  out << YAML::BeginMap;
  const auto entry = [&](const char* key, double v, const char* unit) {
    out << YAML::Key << key << YAML::Value << format_shortest(v) << YAML::Comment(unit);
  };
  out << YAML::Key << "rostopic" << YAML::Value << std::string(rostopic);
  entry("update_rate", model.update_rate_hz, "Hz");
  entry("accelerometer_noise_density", kalibr_value(model.acc, NoiseTerm::kRandomWalk),
        "m/s^2/sqrt(Hz)");
  entry("accelerometer_random_walk", kalibr_value(model.acc, NoiseTerm::kRateRandomWalk),
        "m/s^3/sqrt(Hz)");
  entry("gyroscope_noise_density", kalibr_value(model.gyro, NoiseTerm::kRandomWalk),
        "rad/s/sqrt(Hz)");
  entry("gyroscope_random_walk", kalibr_value(model.gyro, NoiseTerm::kRateRandomWalk),
        "rad/s^2/sqrt(Hz)");
  out << YAML::EndMap;
  if (!out.good()) throw std::logic_error("Kalibr YAML emitter: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

void write_kalibr_yaml(const fs::path& path, const NoiseModel& model, std::string_view rostopic) {
  write_text_file(path, format_kalibr_yaml(model, rostopic));
}

NoiseModel parse_kalibr_yaml(std::string_view text, std::string_view source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(std::string(source) + ":" + std::to_string(e.mark.line + 1) +
                             ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) {
    throw std::runtime_error(std::string(source) +
                             ": expected a YAML mapping with the Kalibr IMU noise keys");
  }
  NoiseModel m;
  for (NoiseTerm t : est::kNoiseTerms) {
    m.gyro.set_all(t, 0.0);
    m.acc.set_all(t, 0.0);
  }
  m.update_rate_hz = yaml_number(root, "update_rate", source);
  if (!(m.update_rate_hz > 0.0)) {
    throw std::runtime_error(std::string(source) + ":" + yaml_line(root["update_rate"]) +
                             " update_rate must be > 0");
  }
  m.acc.set_all(NoiseTerm::kRandomWalk, yaml_number(root, "accelerometer_noise_density", source));
  m.acc.set_all(NoiseTerm::kRateRandomWalk, yaml_number(root, "accelerometer_random_walk", source));
  m.gyro.set_all(NoiseTerm::kRandomWalk, yaml_number(root, "gyroscope_noise_density", source));
  m.gyro.set_all(NoiseTerm::kRateRandomWalk, yaml_number(root, "gyroscope_random_walk", source));
  return m;
}

NoiseModel read_kalibr_yaml(const fs::path& path) {
  return parse_kalibr_yaml(read_text_file(path), path.string());
}

std::string format_noise_json(const NoiseModel& model) {
  model.validate();
  Json root;
  root["format"] = "imurig-noise-model";
  root["version"] = 1;
  root["update_rate_hz"] = model.update_rate_hz;
  for (ImuTriad triad : {ImuTriad::kGyro, ImuTriad::kAcc}) {
    Json& t = root[std::string(est::to_string(triad))];
    for (std::size_t a = 0; a < 3; ++a) {
      const est::AxisNoise& axis = model.triad(triad).axes[a];
      Json& j = t[kAxisNames[a]];
      for (NoiseTerm term : est::kNoiseTerms) {
        j[std::string(est::to_string(term))] = term_json(triad, term, axis[term]);
      }
      j["bias_instability_tau_s"] = number_or_null(axis.bias_instability_tau_s);
    }
  }
  return root.dump(2) + "\n";
}

void write_noise_json(const fs::path& path, const NoiseModel& model) {
  write_text_file(path, format_noise_json(model));
}

NoiseModel parse_noise_json(std::string_view text, std::string_view source) {
  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw std::runtime_error(std::string(source) + ": not valid JSON: " + e.what());
  }
  const JsonReader r(source);
  const Json& format = r.member(root, "format", "");
  if (!format.is_string() || format.get<std::string>() != "imurig-noise-model") {
    r.fail("format", "expected \"imurig-noise-model\"");
  }
  const Json& version = r.member(root, "version", "");
  if (!version.is_number_integer() || version.get<int>() != 1) r.fail("version", "expected 1");
  NoiseModel m;
  m.update_rate_hz = r.number(r.member(root, "update_rate_hz", ""), "update_rate_hz", false);
  for (ImuTriad triad : {ImuTriad::kGyro, ImuTriad::kAcc}) {
    const std::string tname(est::to_string(triad));
    const Json& t = r.member(root, tname, "");
    for (std::size_t a = 0; a < 3; ++a) {
      const std::string apath = tname + "." + kAxisNames[a];
      const Json& j = r.member(t, kAxisNames[a], tname);
      est::AxisNoise& axis = m.triad(triad).axes[a];
      for (NoiseTerm term : est::kNoiseTerms) {
        const std::string key(est::to_string(term));
        const std::string p = apath + "." + key;
        const Json& tj = r.member(j, key, apath);
        TermValue& v = axis[term];
        v.status = r.status(r.member(tj, "status", p), p + ".status");
        const Json& si = r.member(tj, "si", p);
        v.value = r.number(r.member(si, "value", p + ".si"), p + ".si.value", false);
        v.lower = r.number(r.member(si, "lower", p + ".si"), p + ".si.lower", true);
        v.upper = r.number(r.member(si, "upper", p + ".si"), p + ".si.upper", true);
        const auto w = tj.find("window_s");
        if (w != tj.end() && !w->is_null()) {
          if (!w->is_array() || w->size() != 2) r.fail(p + ".window_s", "expected [lower, upper]");
          v.window_lower_s = r.number((*w)[0], p + ".window_s[0]", false);
          v.window_upper_s = r.number((*w)[1], p + ".window_s[1]", false);
        }
      }
      axis.bias_instability_tau_s = r.number(r.member(j, "bias_instability_tau_s", apath),
                                             apath + ".bias_instability_tau_s", true);
    }
  }
  try {
    m.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string(source) + ": " + e.what());
  }
  return m;
}

NoiseModel read_noise_json(const fs::path& path) {
  return parse_noise_json(read_text_file(path), path.string());
}

NoiseModel read_noise_model(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const std::string text = read_text_file(path);
  bool json = ext == ".json";
  if (ext != ".json" && ext != ".yaml" && ext != ".yml") {
    const auto first = text.find_first_not_of(" \t\r\n");
    json = first != std::string::npos && text[first] == '{';
  }
  return json ? parse_noise_json(text, path.string()) : parse_kalibr_yaml(text, path.string());
}

}  // namespace imurig::io
