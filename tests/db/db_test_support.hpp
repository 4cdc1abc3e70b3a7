// Helpers shared by the database tests: a temporary directory, a fixed clock, deterministic
// sample data and the consistency check every test ends with.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "db/metric_rows.hpp"
#include "db/records.hpp"
#include "db/sqlite.hpp"
#include "db/store.hpp"
#include "estimators/types.hpp"

namespace imurig::db::test {

/// A fresh directory under the system temp dir, removed with everything in it at scope exit.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "imurig-db-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path file(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Wall clock fixed at 2025-03-14T09:26:53.589Z, one millisecond further at every call.
inline WallClock fixed_clock() {
  auto t = std::make_shared<std::chrono::system_clock::time_point>(
      std::chrono::system_clock::time_point(std::chrono::milliseconds(1741944413589)));
  return [t] {
    *t += std::chrono::milliseconds(1);
    return *t;
  };
}

inline StoreOptions test_options() {
  StoreOptions o;
  o.clock = fixed_clock();
  return o;
}

/// Deterministic bytes covering every byte value (a stand-in for a module recording file).
inline std::vector<std::uint8_t> recording_bytes(std::size_t size, std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> bytes(size);
  for (std::size_t i = 0; i < size; ++i) {
    bytes[i] = i < 256 ? static_cast<std::uint8_t>(i) : static_cast<std::uint8_t>(rng() >> 56);
  }
  return bytes;
}

/// A turning-table truth: rest, rotation about z at `rate_dps`, rest; 100 Hz.
inline std::vector<est::TruthSample> truth_series(std::size_t n, double rate_dps = 90.0,
                                                  bool with_bias = true) {
  std::vector<est::TruthSample> out(n);
  const double rate = rate_dps * kDegToRad;
  double angle = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool moving = i > n / 4 && i < 3 * n / 4;
    if (moving) angle += rate * 0.01;
    out[i].t_ns = static_cast<std::int64_t>(i) * 10'000'000 + 123;
    out[i].q_wb = Quat(std::cos(angle / 2), 0.0, 0.0, std::sin(angle / 2));
    out[i].table_rate_rad_s = moving ? rate : 0.0;
    out[i].in_motion = moving;
    if (with_bias) out[i].gyro_bias_rad_s = Vec3(1e-3, -2e-3, 3e-4 * static_cast<double>(i));
  }
  return out;
}

inline std::vector<est::EstimateSample> estimate_series(std::size_t n) {
  std::vector<est::EstimateSample> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 0.001 * static_cast<double>(i);
    out[i].t_ns = static_cast<std::int64_t>(i) * 10'000'000 + 123;
    out[i].q_wb = Quat(std::cos(a), std::sin(a) * 0.1, 0.0, std::sin(a));
    out[i].gyro_bias = Vec3(1e-4 * a, 2e-4, -3e-4);
    out[i].flags = static_cast<std::uint32_t>(i % 7);
  }
  return out;
}

/// `count` metrics with unique names, one NaN among them.
inline std::vector<MetricValue> sample_metrics(std::size_t count) {
  std::vector<MetricValue> m;
  for (std::size_t i = 0; i < count; ++i) {
    m.push_back({"metric_" + std::to_string(100 + i), 0.25 * static_cast<double>(i) + 1e-9, "deg"});
  }
  if (count > 3) m[3].value = std::nan("");
  return m;
}

inline NewCampaign sample_campaign(const std::string& name = "table4") {
  NewCampaign c;
  c.name = name;
  c.operator_name = "lab";
  c.rig_kind = RigKind::kSimulation;
  c.sequence_path = "sequences/table4.toml";
  c.sequence_text = "[campaign]\nname = \"" + name + "\"\n";
  c.failure_policy = {{"on_failure", "retry"}, {"max_attempts", 2}};
  c.seed = 7;
  c.program_version = "imurig 0.1.0-test";
  return c;
}

inline std::vector<NewRun> sample_runs(int count = 3) {
  std::vector<NewRun> runs;
  const double rates[] = {18.0, 36.0, 90.0, 180.0, 270.0, 360.0};
  for (int i = 0; i < count; ++i) {
    NewRun r;
    r.rate_dps = rates[i % 6];
    r.name = "rate-" + std::to_string(static_cast<int>(r.rate_dps));
    r.revolutions = 13.0 + i;
    r.record_s = 600.0;
    r.plan = {{"phases", nlohmann::json::array({{{"rest_s", 100}}, {{"rate_dps", r.rate_dps}}})}};
    r.seed = 1000u + static_cast<unsigned>(i);
    runs.push_back(r);
  }
  return runs;
}

inline DeviceIdentity sample_devices() {
  DeviceIdentity d;
  d.turntable_id = "sim-stage-1";
  d.turntable_firmware = "7.38";
  d.module_serial = "M-0042";
  d.module_firmware = "1.2.0";
  d.sensor_firmware = "bno055 sw 0x0311";
  d.details = {{"port", "sim"}};
  return d;
}

inline NewAnalysis sample_analysis(std::string estimator, std::string init, std::size_t metrics,
                                   std::span<const est::EstimateSample> estimates = {}) {
  NewAnalysis a;
  a.estimator = std::move(estimator);
  a.init_mode = std::move(init);
  a.params = {{"k_p", 3.6}, {"k_i", 0.2}};
  a.params_fingerprint = "k_i=0.2;k_p=3.6";
  a.program_version = "imurig 0.1.0-test";
  a.metrics = sample_metrics(metrics);
  a.estimates = estimates;
  return a;
}

/// integrity_check ok, no broken foreign key, every store invariant holds.
inline void expect_consistent(const std::filesystem::path& path) {
  Store store(path, test_options());
  const auto integrity = store.database().integrity_check();
  ASSERT_EQ(integrity.size(), 1u) << integrity.front();
  EXPECT_EQ(integrity.front(), "ok");
  EXPECT_TRUE(store.database().foreign_key_check().empty());
  const auto problems = store.check_invariants();
  for (const auto& p : problems) ADD_FAILURE() << path << ": " << p;
}

inline std::int64_t count_rows(Database& db, const std::string& sql) {
  Statement st(db, sql);
  st.step();
  return st.column_int(0);
}

}  // namespace imurig::db::test
