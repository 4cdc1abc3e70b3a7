#include "sequences/sequence_parser.hpp"

#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "sequences/mounting_toml.hpp"
#include "sequences/suggest.hpp"
#include "sequences/toml_reader.hpp"

namespace imurig::seq {
namespace {

using namespace std::string_view_literals;

constexpr std::array kTopKeys{"format"sv, "name"sv,       "operator"sv, "notes"sv,
                              "rig"sv,    "on_failure"sv, "defaults"sv, "runs"sv};
constexpr std::array kRigKeys{"table_accel_dps2"sv, "mounting_radius_m"sv, "mounting_orientation"sv,
                              "sensor"sv};
constexpr std::array kSensorKeys{
    "gyro_range_dps"sv,   "gyro_bandwidth_hz"sv,   "acc_range_g"sv,
    "acc_bandwidth_hz"sv, "imu_rate_hz"sv,         "mag_output_rate_hz"sv,
    "mag_read_rate_hz"sv, "temperature_rate_hz"sv, "mode"sv};
constexpr std::array kPolicyKeys{"action"sv, "retries"sv, "then"sv};
constexpr std::array kActionNames{"retry"sv, "skip"sv, "stop"sv};
constexpr std::array kExhaustedNames{"skip"sv, "stop"sv};
// Keys a run may inherit from [defaults] or from its base run.
constexpr std::array kInheritableKeys{"record_length_s"sv, "rest_before_s"sv, "rate_dps"sv,
                                      "revolutions"sv,     "rotate_s"sv,      "phases"sv};
constexpr std::array kRunKeys{"name"sv,     "base"sv,        "record_length_s"sv, "rest_before_s"sv,
                              "rate_dps"sv, "revolutions"sv, "rotate_s"sv,        "phases"sv};
// The compact form of a run: rest_before_s, then rate_dps for revolutions or rotate_s, then rest
// until the record ends (the paper's procedure).
constexpr std::array kCompactKeys{"rest_before_s"sv, "rate_dps"sv, "revolutions"sv, "rotate_s"sv};
constexpr std::array kPhaseKinds{"rest"sv, "rotate"sv, "rest_until_end"sv, "static"sv};
constexpr std::array kRestKeys{"kind"sv, "duration_s"sv};
constexpr std::array kRotateKeys{"kind"sv, "rate_dps"sv, "duration_s"sv, "revolutions"sv};
constexpr std::array kUntilEndKeys{"kind"sv};
constexpr std::array kStaticKeys{"kind"sv, "hours"sv, "duration_s"sv};

// One key of a run after inheritance: the value, where its key was written, and whose it is
// ("[defaults]", "run 'a'") for messages.
struct Field {
  const toml::node* value = nullptr;
  SourcePos key_pos;
  std::string owner;
};
using Fields = std::map<std::string, Field, std::less<>>;

class Parser {
 public:
  explicit Parser(std::string file) : in_(std::move(file)) {}

  Campaign parse(std::string_view text) {
    const toml::table root = parse_toml(text, in_.file());
    c_.source_file = in_.file();
    in_.check_keys(root, kTopKeys, "the campaign's top level");
    parse_metadata(root);
    if (const toml::node* rig = root.get("rig")) parse_rig(in_.table(*rig, "'rig'"));
    if (const toml::node* policy = root.get("on_failure")) {
      parse_policy(in_.table(*policy, "'on_failure'"));
    }
    if (const toml::node* defaults = root.get("defaults")) {
      const toml::table& t = in_.table(*defaults, "'defaults'");
      check_table_keys(t, kInheritableKeys, "[defaults]");
      defaults_ = own_fields(t, "[defaults]");
      check_shape(defaults_, "[defaults]");
    }
    parse_runs(root);
    return std::move(c_);
  }

 private:
  // TOML's classic trap: a top-level key written after a [table] header belongs to that table.
  // Say so instead of suggesting a lookalike key of the table.
  void check_table_keys(const toml::table& t, std::span<const std::string_view> known,
                        std::string_view what) const {
    for (const auto& [key, value] : t) {
      bool own = false;
      for (std::string_view k : known) own = own || k == key.str();
      bool top = false;
      for (std::string_view k : kTopKeys) top = top || k == key.str();
      if (own || !top) continue;
      in_.fail(
          TomlReader::pos(key.source()),
          fmt::format("'{0}' is a top-level key but is written inside {1}: in TOML every key "
                      "after a [table] header belongs to that table; move '{0}' above the "
                      "first [table]{2}",
                      key.str(), what, key.str() == "runs" ? " or write [[runs]] tables" : ""));
    }
    in_.check_keys(t, known, what);
  }

  void note(std::string key, const toml::node& value) {
    c_.setting_pos[std::move(key)] = TomlReader::pos(value);
  }

  void parse_metadata(const toml::table& root) {
    if (const toml::node* f = root.get("format")) {
      const std::int64_t format = in_.integer(*f, "'format'");
      if (format < 1 || format > kSequenceFormat) {
        in_.fail(*f,
                 fmt::format("format {} is not one this program reads (1 to {}){}", format,
                             kSequenceFormat,
                             format > kSequenceFormat ? ": the file is newer than imurig" : ""));
      }
      c_.format = static_cast<int>(format);
      note("format", *f);
    }
    const toml::node* name = root.get("name");
    if (name == nullptr) in_.fail(SourcePos{1, 1}, "the campaign needs a name: name = \"…\"");
    c_.metadata.name = in_.string(*name, "'name'");
    if (c_.metadata.name.empty()) in_.fail(*name, "the campaign's name is empty");
    note("name", *name);
    if (const toml::node* op = root.get("operator")) {
      c_.metadata.operator_name = in_.string(*op, "'operator'");
    }
    if (const toml::node* notes = root.get("notes")) {
      c_.metadata.notes = in_.string(*notes, "'notes'");
    }
  }

  void parse_rig(const toml::table& rig) {
    check_table_keys(rig, kRigKeys, "[rig]");
    RigSettings& r = c_.rig;
    if (const toml::node* a = rig.get("table_accel_dps2")) {
      r.table_accel_dps2 = in_.number(*a, "'rig.table_accel_dps2'");
      note("rig.table_accel_dps2", *a);
    }
    if (const toml::node* radius = rig.get("mounting_radius_m")) {
      r.mounting_radius_m = in_.number(*radius, "'rig.mounting_radius_m'");
      note("rig.mounting_radius_m", *radius);
    }
    if (const toml::node* o = rig.get("mounting_orientation")) {
      r.mounting_orientation = parse_mounting_orientation(in_, *o, "'rig.mounting_orientation'");
      note("rig.mounting_orientation", *o);
    }
    if (const toml::node* sensor = rig.get("sensor")) {
      parse_sensor(in_.table(*sensor, "'rig.sensor'"));
    }
  }

 private:
  void parse_sensor(const toml::table& s) {
    check_table_keys(s, kSensorKeys, "[rig.sensor]");
    SensorConfig& cfg = c_.rig.sensor;
    const auto number = [&](std::string_view key, double& out) {
      if (const toml::node* v = s.get(key)) {
        out = in_.number(*v, fmt::format("'rig.sensor.{}'", key));
        note(fmt::format("rig.sensor.{}", key), *v);
      }
    };
    number("gyro_range_dps", cfg.gyro_range_dps);
    number("gyro_bandwidth_hz", cfg.gyro_bandwidth_hz);
    number("acc_range_g", cfg.acc_range_g);
    number("acc_bandwidth_hz", cfg.acc_bandwidth_hz);
    number("imu_rate_hz", cfg.imu_rate_hz);
    number("mag_output_rate_hz", cfg.mag_output_rate_hz);
    number("mag_read_rate_hz", cfg.mag_read_rate_hz);
    number("temperature_rate_hz", cfg.temperature_rate_hz);
    if (const toml::node* m = s.get("mode")) {
      const std::string name = in_.string(*m, "'rig.sensor.mode'");
      const auto mode = parse_sensor_mode(name);
      if (!mode) {
        in_.fail(*m, fmt::format("unknown sensor mode '{}'{}", name,
                                 suggestion_suffix(name, sensor_mode_names())));
      }
      cfg.mode = *mode;
      note("rig.sensor.mode", *m);
    }
  }

  FailureAction parse_action(const toml::node& node, std::string_view key,
                             std::span<const std::string_view> allowed) {
    const std::string name = in_.string(node, fmt::format("'on_failure.{}'", key));
    for (std::string_view a : allowed) {
      if (a == name) {
        return name == "retry"  ? FailureAction::kRetry
               : name == "skip" ? FailureAction::kSkip
                                : FailureAction::kStop;
      }
    }
    in_.fail(node, fmt::format("unknown on_failure.{} '{}'{}", key, name,
                               suggestion_suffix(name, allowed)));
  }

  void parse_policy(const toml::table& t) {
    check_table_keys(t, kPolicyKeys, "[on_failure]");
    FailurePolicy& p = c_.on_failure;
    if (const toml::node* a = t.get("action")) {
      p.action = parse_action(*a, "action", kActionNames);
      note("on_failure.action", *a);
    }
    const toml::node* retries = t.get("retries");
    const toml::node* then = t.get("then");
    if (p.action != FailureAction::kRetry) {
      if (const toml::node* extra = retries ? retries : then) {
        in_.fail(*extra, fmt::format("'on_failure.{}' applies only to action = \"retry\"",
                                     retries ? "retries" : "then"));
      }
    }
    if (retries) {
      const std::int64_t n = in_.integer(*retries, "'on_failure.retries'");
      if (n < 0 || n > 100) {
        in_.fail(*retries, fmt::format("on_failure.retries = {} is outside 0…100", n));
      }
      p.retries = static_cast<int>(n);
      note("on_failure.retries", *retries);
    }
    if (then) {
      p.when_exhausted = parse_action(*then, "then", kExhaustedNames);
      note("on_failure.then", *then);
    }
  }

  Fields own_fields(const toml::table& t, const std::string& owner) const {
    Fields f;
    for (const auto& [key, value] : t) {
      if (key.str() == "name" || key.str() == "base") continue;
      f[std::string(key.str())] = Field{&value, TomlReader::pos(key.source()), owner};
    }
    return f;
  }

  // Contradictions within one table: the phase list and the compact form, or both a
  // revolutions count and a duration.
  void check_shape(const Fields& own, const std::string& owner) const {
    if (own.count("phases")) {
      for (std::string_view k : kCompactKeys) {
        if (const auto it = own.find(k); it != own.end()) {
          in_.fail(it->second.key_pos,
                   fmt::format("'{}' cannot be combined with 'phases' in {}: give either a phases "
                               "list or the compact form (rest_before_s, rate_dps, and revolutions "
                               "or rotate_s)",
                               k, owner));
        }
      }
    }
    const auto rev = own.find("revolutions");
    const auto dur = own.find("rotate_s");
    if (rev != own.end() && dur != own.end()) {
      const Field& later =
          rev->second.key_pos.line > dur->second.key_pos.line ? rev->second : dur->second;
      in_.fail(later.key_pos, fmt::format("'revolutions' and 'rotate_s' exclude each other in {}: "
                                          "a rotation lasts either a number of turns or a time",
                                          owner));
    }
  }

  // The run's own keys over what it inherits. A key of one shape in the run replaces the
  // inherited keys of the other shape, so a run may switch form.
  static Fields overlay(Fields parent, const Fields& own) {
    if (own.count("phases")) {
      for (std::string_view k : kCompactKeys) {
        if (const auto it = parent.find(k); it != parent.end()) parent.erase(it);
      }
    }
    if (own.count("rate_dps") || own.count("revolutions") || own.count("rotate_s")) {
      parent.erase("phases");
    }
    if (own.count("revolutions")) parent.erase("rotate_s");
    if (own.count("rotate_s")) parent.erase("revolutions");
    for (const auto& [k, f] : own) parent[k] = f;
    return parent;
  }

  void parse_runs(const toml::table& root) {
    const toml::node* runs_node = root.get("runs");
    if (runs_node == nullptr) {
      in_.fail(SourcePos{1, 1}, "the campaign has no runs: add [[runs]] tables or runs = [ … ]");
    }
    const toml::array& runs = in_.array(*runs_node, "'runs'");
    if (runs.empty()) in_.fail(*runs_node, "the campaign has no runs: 'runs' is empty");

    std::map<std::string, SourcePos, std::less<>> names;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const toml::table& t = in_.table(runs[i], fmt::format("run {}", i + 1));
      const toml::node* name_node = t.get("name");
      if (name_node == nullptr) {
        in_.fail(t, fmt::format("run {} needs a name: name = \"…\"", i + 1));
      }
      std::string name = in_.string(*name_node, fmt::format("the name of run {}", i + 1));
      if (name.empty()) in_.fail(*name_node, fmt::format("run {} has an empty name", i + 1));
      const std::string owner = fmt::format("run '{}'", name);
      in_.check_keys(t, kRunKeys, owner);
      if (const auto it = names.find(name); it != names.end()) {
        in_.fail(*name_node, fmt::format("run name '{}' is used twice (first at line {})", name,
                                         it->second.line));
      }
      names.emplace(name, TomlReader::pos(*name_node));
      RawRun raw;
      raw.table = &t;
      raw.name = std::move(name);
      raw.own = own_fields(t, owner);
      check_shape(raw.own, owner);
      raws_.push_back(std::move(raw));
    }
    for (std::size_t i = 0; i < raws_.size(); ++i) c_.runs.push_back(build_run(i));
  }

  struct RawRun {
    const toml::table* table = nullptr;
    std::string name;
    Fields own;
    std::optional<Fields> resolved;
    bool visiting = false;
  };

  const Fields& resolve(std::size_t i) {
    RawRun& r = raws_[i];
    if (r.resolved) return *r.resolved;
    const toml::node* base_node = r.table->get("base");
    if (base_node == nullptr) {
      r.resolved = overlay(defaults_, r.own);
      return *r.resolved;
    }
    const std::string base = in_.string(*base_node, fmt::format("'base' of run '{}'", r.name));
    std::size_t b = raws_.size();
    for (std::size_t j = 0; j < raws_.size(); ++j) {
      if (raws_[j].name == base) b = j;
    }
    if (b == raws_.size()) {
      std::vector<std::string_view> names;
      for (const RawRun& other : raws_) names.push_back(other.name);
      in_.fail(*base_node, fmt::format("run '{}': base run '{}' does not exist{}", r.name, base,
                                       suggestion_suffix(base, names)));
    }
    if (b == i || raws_[b].visiting) {
      in_.fail(*base_node,
               fmt::format("run '{}' inherits from itself through base = '{}'", r.name, base));
    }
    r.visiting = true;
    const Fields& parent = resolve(b);
    raws_[i].visiting = false;
    raws_[i].resolved = overlay(parent, raws_[i].own);
    return *raws_[i].resolved;
  }

  double number_field(const Field& f, std::string_view key, const std::string& run) const {
    return in_.number(*f.value, fmt::format("'{}' of run '{}'", key, run));
  }

  Run build_run(std::size_t i) {
    const Fields fields = resolve(i);
    const RawRun& raw = raws_[i];
    Run run;
    run.name = raw.name;
    run.where = TomlReader::pos(*raw.table);
    if (const toml::node* b = raw.table->get("base")) run.base = b->value_or(std::string());
    if (const auto it = fields.find("record_length_s"); it != fields.end()) {
      run.record_length_s = number_field(it->second, "record_length_s", run.name);
      run.record_length_where = TomlReader::pos(*it->second.value);
    }

    if (const auto it = fields.find("phases"); it != fields.end()) {
      const toml::array& list =
          in_.array(*it->second.value, fmt::format("'phases' of run '{}'", run.name));
      if (list.empty()) {
        in_.fail(*it->second.value, fmt::format("run '{}' has an empty phases list", run.name));
      }
      for (std::size_t p = 0; p < list.size(); ++p) {
        run.phases.push_back(parse_phase(list[p], p, run.name));
      }
    } else {
      build_compact(fields, run);
    }

    for (std::size_t p = 0; p < run.phases.size(); ++p) {
      const Phase& ph = run.phases[p];
      if (ph.kind != Phase::Kind::kRestUntilEnd) continue;
      if (p + 1 != run.phases.size()) {
        in_.fail(ph.where, fmt::format("rest_until_end must be the last phase of run '{}' "
                                       "(it is phase {} of {})",
                                       run.name, p + 1, run.phases.size()));
      }
      if (!run.record_length_s) {
        in_.fail(ph.where, fmt::format("run '{}' rests until the record ends but has no "
                                       "record_length_s (give it in the run or in [defaults])",
                                       run.name));
      }
    }
    return run;
  }

  void build_compact(const Fields& fields, Run& run) const {
    const auto rate = fields.find("rate_dps");
    const auto rev = fields.find("revolutions");
    const auto dur = fields.find("rotate_s");
    if (rate == fields.end()) {
      if (rev != fields.end() || dur != fields.end()) {
        const Field& f = rev != fields.end() ? rev->second : dur->second;
        in_.fail(f.key_pos, fmt::format("run '{}': '{}' needs a rate: rate_dps = …", run.name,
                                        rev != fields.end() ? "revolutions" : "rotate_s"));
      }
      in_.fail(run.where, fmt::format("run '{}' has no phases: give phases = [ … ] or rate_dps "
                                      "with revolutions or rotate_s",
                                      run.name));
    }
    if (rev == fields.end() && dur == fields.end()) {
      in_.fail(rate->second.key_pos,
               fmt::format("run '{}': rate_dps needs 'revolutions' or 'rotate_s' (how far or how "
                           "long to rotate)",
                           run.name));
    }
    if (const auto rest = fields.find("rest_before_s"); rest != fields.end()) {
      const double d = number_field(rest->second, "rest_before_s", run.name);
      if (d != 0.0) {
        Phase p = Phase::rest(d);
        p.where = p.amount_where = TomlReader::pos(*rest->second.value);
        run.phases.push_back(p);
      }
    }
    const double rate_dps = number_field(rate->second, "rate_dps", run.name);
    Phase turn = rev != fields.end()
                     ? Phase::rotate_revolutions(rate_dps,
                                                 number_field(rev->second, "revolutions", run.name))
                     : Phase::rotate_for(rate_dps, number_field(dur->second, "rotate_s", run.name));
    turn.where = turn.rate_where = TomlReader::pos(*rate->second.value);
    turn.amount_where =
        TomlReader::pos(rev != fields.end() ? *rev->second.value : *dur->second.value);
    run.phases.push_back(turn);
    if (!run.record_length_s) {
      in_.fail(run.where, fmt::format("run '{}' needs record_length_s (in the run or in "
                                      "[defaults]): the compact form rests until the record ends",
                                      run.name));
    }
    Phase until = Phase::rest_until_end();
    until.where = run.record_length_where;
    run.phases.push_back(until);
  }

  Phase parse_phase(const toml::node& node, std::size_t index, const std::string& run) const {
    const std::string label = fmt::format("phase {} of run '{}'", index + 1, run);
    const toml::table& t = in_.table(node, label);
    const toml::node* kind_node = t.get("kind");
    if (kind_node == nullptr) {
      in_.fail(t,
               fmt::format("{} needs a kind: one of rest, rotate, rest_until_end, static", label));
    }
    const std::string kind = in_.string(*kind_node, fmt::format("the kind of {}", label));
    const auto number = [&](std::string_view key) -> std::optional<double> {
      const toml::node* v = t.get(key);
      if (v == nullptr) return std::nullopt;
      return in_.number(*v, fmt::format("'{}' of {}", key, label));
    };
    const auto value_pos = [&](std::string_view key) {
      const toml::node* v = t.get(key);
      return v ? TomlReader::pos(*v) : SourcePos{};
    };
    const auto exactly_one = [&](std::string_view a, std::string_view b) {
      const bool has_a = t.contains(a);
      const bool has_b = t.contains(b);
      if (has_a == has_b) {
        in_.fail(has_a ? value_pos(b) : TomlReader::pos(t),
                 fmt::format("{} ({}) needs exactly one of '{}' and '{}'", label, kind, a, b));
      }
      return has_a ? a : b;
    };

    Phase p;
    if (kind == "rest") {
      in_.check_keys(t, kRestKeys, "a rest phase (" + label + ")");
      const auto d = number("duration_s");
      if (!d) in_.fail(t, label + " (rest) needs duration_s");
      p = Phase::rest(*d);
      p.amount_where = value_pos("duration_s");
    } else if (kind == "rotate") {
      in_.check_keys(t, kRotateKeys, "a rotate phase (" + label + ")");
      const auto rate = number("rate_dps");
      if (!rate) in_.fail(t, label + " (rotate) needs rate_dps");
      const std::string_view amount = exactly_one("revolutions", "duration_s");
      p = amount == "revolutions" ? Phase::rotate_revolutions(*rate, *number("revolutions"))
                                  : Phase::rotate_for(*rate, *number("duration_s"));
      p.rate_where = value_pos("rate_dps");
      p.amount_where = value_pos(amount);
    } else if (kind == "rest_until_end") {
      in_.check_keys(t, kUntilEndKeys, "a rest_until_end phase (" + label + ")");
      p = Phase::rest_until_end();
    } else if (kind == "static") {
      in_.check_keys(t, kStaticKeys, "a static phase (" + label + ")");
      const std::string_view amount = exactly_one("hours", "duration_s");
      p = amount == "hours" ? Phase::static_hours(*number("hours"))
                            : Phase::rest(*number("duration_s"));
      p.kind = Phase::Kind::kStatic;
      p.amount_where = value_pos(amount);
    } else {
      in_.fail(*kind_node, fmt::format("unknown phase kind '{}' in {}{}", kind, label,
                                       suggestion_suffix(kind, kPhaseKinds)));
    }
    p.where = TomlReader::pos(t);
    return p;
  }

  TomlReader in_;
  Campaign c_;
  Fields defaults_;
  std::vector<RawRun> raws_;
};

}  // namespace

Campaign parse_campaign_file(const std::filesystem::path& path) {
  const std::string text = read_text_file(path);
  return Parser(path.string()).parse(text);
}

Campaign parse_campaign_string(std::string_view text, std::string file_name) {
  return Parser(std::move(file_name)).parse(text);
}

std::filesystem::path shipped_sequences_dir() {
  // An installed program (PREFIX/bin/rig) reads the campaigns installed beside it
  // (PREFIX/share/imurig/sequences, cmake/Install.cmake); a program in the build tree reads the
  // source tree's.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed =
        exe.parent_path().parent_path() / IMURIG_INSTALL_DATADIR / "imurig" / "sequences";
    if (std::filesystem::is_directory(installed, ec)) return installed;
  }
  return IMURIG_SEQUENCES_DIR;
}

std::filesystem::path resolve_campaign_path(std::string_view arg) {
  const std::filesystem::path given(arg);
  std::error_code ec;
  if (std::filesystem::is_regular_file(given, ec)) return given;
  if (given.has_parent_path() || arg.empty()) return given;
  std::filesystem::path shipped = shipped_sequences_dir() / given;
  if (!shipped.has_extension()) shipped += ".toml";
  if (std::filesystem::is_regular_file(shipped, ec)) return shipped;
  return given;
}

}  // namespace imurig::seq
