#include "rig/results/compare.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include "estimators/registry.hpp"

namespace imurig::results {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Rates equal to 1e-6 °/s share a column (commanded rates are stored as given in the sequence).
std::int64_t rate_key(double rate_dps) {
  return std::llround(rate_dps * 1e6);
}

std::string rate_label(double rate_dps) {
  return fmt::format("{:g} dps", rate_dps);
}

// The paper's estimators first, in its column order, then the registry's.
int estimator_rank(const std::string& name) {
  static const std::vector<std::string> paper = {"eskf", "pcf", "dcf"};
  const auto p = std::find(paper.begin(), paper.end(), name);
  if (p != paper.end()) return static_cast<int>(p - paper.begin());
  const auto names = est::estimator_names();
  const auto r = std::find(names.begin(), names.end(), name);
  return 10 + static_cast<int>(r - names.begin());
}

std::string upper(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

using EstimatorKey = std::tuple<int, std::string, std::string>;  // rank, estimator, init
EstimatorKey estimator_key(const MetricSample& s) {
  return {estimator_rank(s.estimator), s.estimator, s.init_mode};
}

io::Cell sd_cell(const Summary& s) {
  return s.n >= 2 ? io::Cell(s.sd) : io::Cell();
}
io::Cell mean_cell(const Summary& s) {
  return s.n ? io::Cell(s.mean) : io::Cell();
}

}  // namespace

Summary summarise(const std::vector<double>& values) {
  Summary s;
  double sum = 0.0;
  s.min = std::numeric_limits<double>::infinity();
  s.max = -std::numeric_limits<double>::infinity();
  for (double v : values) {
    if (!std::isfinite(v)) {
      ++s.missing;
      continue;
    }
    ++s.n;
    sum += v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  if (s.n == 0) {
    s.mean = s.min = s.max = s.sd = kNaN;
    return s;
  }
  s.mean = sum / static_cast<double>(s.n);
  // Two-pass variance: the values are RMSEs of similar size, but a second pass costs nothing here
  // and avoids the cancellation of the one-pass sum-of-squares form.
  double ss = 0.0;
  for (double v : values) {
    if (std::isfinite(v)) ss += (v - s.mean) * (v - s.mean);
  }
  s.sd = s.n >= 2 ? std::sqrt(ss / static_cast<double>(s.n - 1)) : kNaN;
  return s;
}

io::ResultTable estimators_by_rate(const std::vector<MetricSample>& samples) {
  std::map<std::int64_t, double> rates;  // key → rate
  std::map<EstimatorKey, std::map<std::int64_t, std::vector<double>>> cells;
  for (const MetricSample& s : samples) {
    rates.emplace(rate_key(s.rate_dps), s.rate_dps);
    cells[estimator_key(s)][rate_key(s.rate_dps)].push_back(s.value);
  }
  std::map<std::int64_t, bool> repeated;
  for (const auto& [key, by_rate] : cells) {
    for (const auto& [rate, values] : by_rate) repeated[rate] = repeated[rate] || values.size() > 1;
  }
  std::vector<io::Column> columns = {{"estimator"}, {"init"}};
  for (const auto& [key, rate] : rates) {
    columns.push_back({rate_label(rate), 4});
    if (repeated[key]) {
      columns.push_back({rate_label(rate) + " sd", 4});
      columns.push_back({rate_label(rate) + " n", 0});
    }
  }
  io::ResultTable table(std::move(columns));
  for (const auto& [key, by_rate] : cells) {
    std::vector<io::Cell> row = {std::get<1>(key), std::get<2>(key)};
    for (const auto& [rate, label] : rates) {
      const auto it = by_rate.find(rate);
      const Summary s = it == by_rate.end() ? Summary{} : summarise(it->second);
      row.push_back(mean_cell(s));
      if (repeated[rate]) {
        row.push_back(sd_cell(s));
        row.push_back(static_cast<std::int64_t>(s.n));
      }
    }
    table.add_row(std::move(row));
  }
  return table;
}

io::ResultTable paper_table5(db::Store& store, const RunFilter& filter,
                             const std::string& init_mode) {
  static const std::vector<std::pair<std::string, std::string>> kRows = {
      {"q_rmse_w", "RMSE(q_w)"},          {"q_rmse_x", "RMSE(q_x)"},
      {"q_rmse_y", "RMSE(q_y)"},          {"q_rmse_z", "RMSE(q_z)"},
      {"gyro_bias_rmse_x", "RMSE(w_bx)"}, {"gyro_bias_rmse_y", "RMSE(w_by)"},
      {"gyro_bias_rmse_z", "RMSE(w_bz)"}};
  RunFilter f = filter;
  f.init_mode = init_mode;
  // Column = (slot, estimator rank, estimator), one per run slot of each campaign; a retried
  // slot shows its newest attempt (the filter's latest-attempt rule).
  f.latest_attempt_only = true;
  using ColumnKey = std::tuple<std::int64_t, std::int64_t, int, std::string>;  // campaign, slot
  std::map<ColumnKey, std::map<std::string, double>> values;
  std::map<ColumnKey, double> rate_of;
  std::vector<std::int64_t> campaigns;
  for (const auto& [metric, label] : kRows) {
    for (const MetricSample& s : fetch_metric(store, f, metric)) {
      const ColumnKey key{s.campaign_id, s.slot, estimator_rank(s.estimator), s.estimator};
      values[key][metric] = s.value;
      rate_of[key] = s.rate_dps;
      if (std::find(campaigns.begin(), campaigns.end(), s.campaign_id) == campaigns.end()) {
        campaigns.push_back(s.campaign_id);
      }
    }
  }
  const bool several_campaigns = campaigns.size() > 1;
  std::vector<io::Column> columns = {{"Versuch / Algorithmus"}};
  for (const auto& [key, v] : values) {
    std::string label = std::to_string(std::get<1>(key)) + " " + upper(std::get<3>(key));
    if (several_campaigns) label = "c" + std::to_string(std::get<0>(key)) + "." + label;
    columns.push_back({label, 4});
  }
  io::ResultTable table(std::move(columns));
  {
    std::vector<io::Cell> rate_row = {std::string("rate_dps")};
    for (const auto& [key, v] : values) rate_row.push_back(rate_of[key]);
    table.add_row(std::move(rate_row));
  }
  for (const auto& [metric, label] : kRows) {
    std::vector<io::Cell> row = {label};
    for (const auto& [key, v] : values) {
      const auto it = v.find(metric);
      row.push_back(it == v.end() ? io::Cell() : io::number_or_missing(it->second));
    }
    table.add_row(std::move(row));
  }
  return table;
}

GroupBy parse_group_by(std::string_view text) {
  if (text == "campaign") return GroupBy::kCampaign;
  if (text == "firmware") return GroupBy::kModuleFirmware;
  if (text == "module") return GroupBy::kModule;
  if (text == "sensor-firmware") return GroupBy::kSensorFirmware;
  if (text == "none") return GroupBy::kNone;
  throw std::invalid_argument("--across '" + std::string(text) +
                              "': expected campaign, firmware, module, sensor-firmware or none");
}

io::ResultTable metric_across(const std::vector<MetricSample>& samples, GroupBy group_by) {
  auto group_of = [&](const MetricSample& s) -> std::string {
    switch (group_by) {
      case GroupBy::kCampaign:
        return s.campaign + " (#" + std::to_string(s.campaign_id) + ")";
      case GroupBy::kModuleFirmware:
        return s.module_firmware.empty() ? "(unknown)" : s.module_firmware;
      case GroupBy::kModule:
        return s.module_serial.empty() ? "(unknown)" : s.module_serial;
      case GroupBy::kSensorFirmware:
        return s.sensor_firmware.empty() ? "(unknown)" : s.sensor_firmware;
      case GroupBy::kNone:
        break;
    }
    return "all";
  };
  // Groups in order of first appearance (run number order), so campaigns read chronologically.
  std::vector<std::string> group_order;
  using Key = std::tuple<std::size_t, int, std::string, std::string, std::int64_t>;
  std::map<Key, std::vector<double>> cells;
  std::map<Key, double> rate_of;
  for (const MetricSample& s : samples) {
    const std::string g = group_of(s);
    auto it = std::find(group_order.begin(), group_order.end(), g);
    if (it == group_order.end()) it = group_order.insert(group_order.end(), g);
    const Key key{static_cast<std::size_t>(it - group_order.begin()), estimator_rank(s.estimator),
                  s.estimator, s.init_mode, rate_key(s.rate_dps)};
    cells[key].push_back(s.value);
    rate_of[key] = s.rate_dps;
  }
  io::ResultTable table({{"group"},
                         {"estimator"},
                         {"init"},
                         {"rate_dps", 1},
                         {"n", 0},
                         {"missing", 0},
                         {"mean", 4},
                         {"sd", 4},
                         {"min", 4},
                         {"max", 4}});
  for (const auto& [key, values] : cells) {
    const Summary s = summarise(values);
    table.add_row({group_order[std::get<0>(key)], std::get<2>(key), std::get<3>(key), rate_of[key],
                   static_cast<std::int64_t>(s.n), static_cast<std::int64_t>(s.missing),
                   mean_cell(s), sd_cell(s), s.n ? io::Cell(s.min) : io::Cell(),
                   s.n ? io::Cell(s.max) : io::Cell()});
  }
  return table;
}

}  // namespace imurig::results
