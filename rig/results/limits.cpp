#include "rig/results/limits.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include "estimators/registry.hpp"
#include "rig/results/run_queries.hpp"
#include "sequences/toml_reader.hpp"

namespace imurig::results {
namespace {

constexpr std::string_view kLimitKeys[] = {"metric", "estimators",   "init",          "rate_dps",
                                           "low",    "marginal_low", "marginal_high", "high"};

std::string bound_text(const std::optional<double>& v, std::string_view none) {
  return v ? fmt::format("{:g}", *v) : std::string(none);
}

int worst(Verdict a, Verdict b) {
  return std::max(static_cast<int>(a), static_cast<int>(b));
}

}  // namespace

std::string_view to_string(Verdict v) {
  switch (v) {
    case Verdict::kPass:
      return "PASS";
    case Verdict::kMarginal:
      return "MARGINAL";
    case Verdict::kFail:
      break;
  }
  return "FAIL";
}

bool Limit::applies_to(const MetricSample& s) const {
  if (!estimators.empty() &&
      std::find(estimators.begin(), estimators.end(), s.estimator) == estimators.end()) {
    return false;
  }
  if (init_mode && *init_mode != s.init_mode) return false;
  if (rate_min_dps && s.rate_dps < *rate_min_dps) return false;
  if (rate_max_dps && s.rate_dps > *rate_max_dps) return false;
  return true;
}

Verdict Limit::judge(double value) const {
  if (!std::isfinite(value)) return Verdict::kFail;  // no value is no pass (OpenHTF: unset fails)
  if ((low && value < *low) || (high && value > *high)) return Verdict::kFail;
  if ((marginal_low && value < *marginal_low) || (marginal_high && value > *marginal_high)) {
    return Verdict::kMarginal;
  }
  return Verdict::kPass;
}

std::string Limit::describe() const {
  std::string text = "[" + bound_text(low, "-inf") + ", " + bound_text(high, "inf") + "]";
  if (marginal_low || marginal_high) {
    text += " pass [" + bound_text(marginal_low ? marginal_low : low, "-inf") + ", " +
            bound_text(marginal_high ? marginal_high : high, "inf") + "]";
  }
  return text;
}

std::vector<Limit> parse_limits(std::string_view text, const std::string& file_name) {
  const seq::TomlReader reader(file_name);
  const toml::table root = seq::parse_toml(text, file_name);
  static constexpr std::string_view kRootKeys[] = {"limit"};
  reader.check_keys(root, kRootKeys, "the limits file");
  const toml::node* list = root.get("limit");
  if (list == nullptr) {
    reader.fail(seq::SourcePos{1, 1}, "no [[limit]] tables: nothing to check");
  }
  std::vector<Limit> limits;
  for (const toml::node& entry : reader.array(*list, "'limit'")) {
    const toml::table& t = reader.table(entry, "each [[limit]]");
    reader.check_keys(t, kLimitKeys, "[[limit]]");
    Limit l;
    l.line = static_cast<int>(t.source().begin.line);
    const std::string where = fmt::format("[[limit]] at line {}", l.line);
    const toml::node* metric = t.get("metric");
    if (metric == nullptr) reader.fail(t, where + " has no 'metric'");
    l.metric = reader.string(*metric, "'metric'");
    if (const toml::node* e = t.get("estimators")) {
      for (const toml::node& name : reader.array(*e, "'estimators'")) {
        std::string n = reader.string(name, "each of 'estimators'");
        if (!est::is_estimator_name(n)) reader.fail(name, "unknown estimator '" + n + "'");
        l.estimators.push_back(std::move(n));
      }
    }
    if (const toml::node* i = t.get("init")) {
      l.init_mode = reader.string(*i, "'init'");
      if (*l.init_mode != "paper" && *l.init_mode != "aligned") {
        reader.fail(*i, "'init' must be paper or aligned, not '" + *l.init_mode + "'");
      }
    }
    if (const toml::node* r = t.get("rate_dps")) {
      const toml::array& range = reader.array(*r, "'rate_dps'");
      if (range.size() != 2) reader.fail(*r, "'rate_dps' must be [min, max]");
      l.rate_min_dps = reader.number(range[0], "the minimum of 'rate_dps'");
      l.rate_max_dps = reader.number(range[1], "the maximum of 'rate_dps'");
      if (*l.rate_min_dps > *l.rate_max_dps)
        reader.fail(*r, "'rate_dps' is [min, max] with min > max");
    }
    auto bound = [&](std::string_view key, std::optional<double>& out) {
      if (const toml::node* b = t.get(key)) {
        out = reader.number(*b, "'" + std::string(key) + "'");
        if (!std::isfinite(*out)) reader.fail(*b, "'" + std::string(key) + "' must be finite");
      }
    };
    bound("low", l.low);
    bound("marginal_low", l.marginal_low);
    bound("marginal_high", l.marginal_high);
    bound("high", l.high);
    if (!l.low && !l.high) reader.fail(t, where + " needs 'low' or 'high' (or both)");
    // The order low ≤ marginal_low ≤ marginal_high ≤ high, over the bounds that are given.
    const std::vector<std::pair<std::string_view, std::optional<double>>> order = {
        {"low", l.low},
        {"marginal_low", l.marginal_low},
        {"marginal_high", l.marginal_high},
        {"high", l.high}};
    for (std::size_t i = 0; i < order.size(); ++i) {
      for (std::size_t j = i + 1; j < order.size(); ++j) {
        if (order[i].second && order[j].second && *order[i].second > *order[j].second) {
          reader.fail(t, fmt::format("{}: {} = {:g} is above {} = {:g}", where, order[i].first,
                                     *order[i].second, order[j].first, *order[j].second));
        }
      }
    }
    limits.push_back(std::move(l));
  }
  return limits;
}

std::vector<Limit> read_limits(const std::filesystem::path& path) {
  return parse_limits(seq::read_text_file(path), path.string());
}

Verdict LimitReport::overall() const {
  if (fail) return Verdict::kFail;
  if (marginal) return Verdict::kMarginal;
  return Verdict::kPass;
}

io::ResultTable LimitReport::checks_table() const {
  io::ResultTable table({{"run", 0},
                         {"slot", 0},
                         {"name"},
                         {"rate_dps", 1},
                         {"estimator"},
                         {"init"},
                         {"metric"},
                         {"value", 4},
                         {"limits"},
                         {"verdict"}});
  for (const LimitCheck& c : checks) {
    table.add_row({c.sample.run_number, c.sample.slot, c.sample.run_name, c.sample.rate_dps,
                   c.sample.estimator, c.sample.init_mode, c.limit->metric,
                   io::number_or_missing(c.sample.value), c.limit->describe(),
                   std::string(to_string(c.verdict))});
  }
  return table;
}

io::ResultTable LimitReport::runs_table() const {
  struct RunTally {
    const MetricSample* sample = nullptr;
    std::int64_t pass = 0, marginal = 0, fail = 0;
    int worst = 0;
  };
  std::map<std::int64_t, RunTally> runs;
  for (const LimitCheck& c : checks) {
    RunTally& t = runs[c.sample.run_number];
    if (t.sample == nullptr) t.sample = &c.sample;
    (c.verdict == Verdict::kPass       ? t.pass
     : c.verdict == Verdict::kMarginal ? t.marginal
                                       : t.fail)++;
    t.worst = worst(static_cast<Verdict>(t.worst), c.verdict);
  }
  io::ResultTable table({{"run", 0},
                         {"slot", 0},
                         {"name"},
                         {"rate_dps", 1},
                         {"checks", 0},
                         {"pass", 0},
                         {"marginal", 0},
                         {"fail", 0},
                         {"verdict"}});
  for (const auto& [number, t] : runs) {
    table.add_row({number, t.sample->slot, t.sample->run_name, t.sample->rate_dps,
                   t.pass + t.marginal + t.fail, t.pass, t.marginal, t.fail,
                   std::string(to_string(static_cast<Verdict>(t.worst)))});
  }
  return table;
}

LimitReport check_limits(db::Store& store, const RunFilter& filter,
                         const std::vector<Limit>& limits, const std::string& limits_file) {
  LimitReport report;
  // One fetch per distinct metric; checks are then ordered by run, estimator, init, limit.
  std::map<std::string, std::vector<MetricSample>> by_metric;
  for (const Limit& l : limits) {
    if (by_metric.count(l.metric)) continue;
    try {
      by_metric[l.metric] = fetch_metric(store, filter, l.metric);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(fmt::format("{}:{}: {}", limits_file, l.line, e.what()));
    }
  }
  using Key = std::tuple<std::int64_t, std::string, std::string, std::size_t>;
  std::map<Key, LimitCheck> ordered;
  for (std::size_t i = 0; i < limits.size(); ++i) {
    const Limit& l = limits[i];
    for (const MetricSample& s : by_metric[l.metric]) {
      if (!l.applies_to(s)) continue;
      ordered[{s.run_number, s.estimator, s.init_mode, i}] = LimitCheck{s, &l, l.judge(s.value)};
    }
  }
  for (auto& [key, check] : ordered) {
    (check.verdict == Verdict::kPass       ? report.pass
     : check.verdict == Verdict::kMarginal ? report.marginal
                                           : report.fail)++;
    report.checks.push_back(std::move(check));
  }
  return report;
}

}  // namespace imurig::results
