// A small results database with known contents for the query, compare and limit tests: every
// run number, rate, device and metric value below is what the tests expect back.
//
//   campaign 1 "march" (2026-03-02), module M01 firmware 1.0.0:
//     run 1: slot 1, 18 °/s, complete       run 2: slot 2, 90 °/s, complete
//     run 3: slot 3, 90 °/s, failed ("stage stalled (FF ST)")
//     run 4: slot 3 attempt 2, 90 °/s, complete
//   campaign 2 "it's; 100%" (2026-04-10), module M_1 firmware 1.1.0:
//     run 5: slot 1, 90 °/s, complete       run 6: slot 2, 270 °/s, complete
//   campaign 3 "static" (2026-05-20), module M01 firmware 1.1.0:
//     run 7: slot 1, static (0 °/s), recorded, no analyses
// Complete runs have analyses of eskf, pcf and dcf (init paper) with
//   total_error_rmse_deg = base(estimator) × (1 + rate/90) + 0.01 × run number,
//   base: eskf 0.5, pcf 1.0, dcf 2.0; q_rmse_w..z = total/100 × (1, 2, 3, 4);
//   gyro_bias_rmse = 1e-3 × (1, 2, 3) × base. Run 6's dcf analysis has no settling time.
#pragma once

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "db/metric_rows.hpp"
#include "db/store.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::results::test {

inline double base_error(const std::string& estimator) {
  if (estimator == "eskf") return 0.5;
  if (estimator == "pcf") return 1.0;
  return 2.0;
}

inline double expected_total(const std::string& estimator, double rate_dps, int run_number) {
  return base_error(estimator) * (1.0 + rate_dps / 90.0) + 0.01 * run_number;
}

class ResultsTestDb {
 public:
  ResultsTestDb() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "imurig-results-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) std::abort();
    dir_ = pattern;
    path_ = dir_ / "results.db";
    build();
  }
  ~ResultsTestDb() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  ResultsTestDb(const ResultsTestDb&) = delete;
  ResultsTestDb& operator=(const ResultsTestDb&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  void set_day(int month, int day) {
    std::tm tm{};
    tm.tm_year = 2026 - 1900;
    tm.tm_mon = month - 1;
    tm.tm_mday = day;
    tm.tm_hour = 9;
    now_ = std::chrono::system_clock::from_time_t(timegm(&tm));
  }

  db::DeviceIdentity devices(const std::string& module, const std::string& firmware) {
    return {.turntable_id = "X-RST120AK #1",
            .turntable_firmware = "7.38",
            .module_serial = module,
            .module_firmware = firmware,
            .sensor_firmware = "0311",
            .details = nlohmann::json::object()};
  }

  void record(db::Store& store, db::RunId run) {
    const std::vector<std::uint8_t> bytes = {1, 2, 3, 4, 5, 6, 7, 8};
    now_ += std::chrono::minutes(3);
    store.store_recording(run, {.bytes = bytes, .file_name = "R.BIN"});
  }

  void complete(db::Store& store, db::RunId run, double rate, int run_number, bool settled = true) {
    record(store, run);
    const db::TruthId truth = store.store_truth(run, {.method = "test", .program_version = "t"});
    for (const std::string estimator : {"eskf", "pcf", "dcf"}) {
      est::RunMetrics m;
      const double total = expected_total(estimator, rate, run_number);
      m.total_error_rmse_deg = total;
      m.quat_component_rmse_wxyz = Eigen::Vector4d(1, 2, 3, 4) * total / 100.0;
      m.gyro_bias_rmse_rad_s = Vec3(1, 2, 3) * 1e-3 * base_error(estimator);
      m.settling_status =
          settled ? est::SettlingStatus::kSettled : est::SettlingStatus::kNeverSettled;
      if (settled) m.settling_time_s = 1.5;
      db::NewAnalysis a;
      a.truth_id = truth;
      a.estimator = estimator;
      a.init_mode = "paper";
      a.params_fingerprint = "fp-" + estimator;
      a.program_version = "t";
      a.metrics = db::metric_rows(m);
      store.store_analysis(run, a);
    }
    store.mark_run_complete(run);
  }

  void build() {
    db::StoreOptions options;
    options.clock = [this] { return now_; };
    options.open.synchronous = "OFF";
    db::Store store(path_, options);

    auto rotation = [](std::string name, double rate) {
      return db::NewRun{.name = std::move(name), .rate_dps = rate, .record_s = 120.0};
    };
    set_day(3, 2);
    const std::vector<db::NewRun> march = {rotation("rate-18", 18), rotation("rate-90", 90),
                                           rotation("rate-90-b", 90)};
    const db::CreatedCampaign c1 = store.create_campaign({.name = "march",
                                                          .sequence_path = "sequences/table4.toml",
                                                          .sequence_text = "a",
                                                          .program_version = "t"},
                                                         march);
    store.mark_run_started(c1.run_ids[0], devices("M01", "1.0.0"));
    complete(store, c1.run_ids[0], 18, 1);
    store.mark_run_started(c1.run_ids[1], devices("M01", "1.0.0"));
    complete(store, c1.run_ids[1], 90, 2);
    store.mark_run_started(c1.run_ids[2], devices("M01", "1.0.0"));
    store.mark_run_failed(c1.run_ids[2], "stage stalled (FF ST)");
    const db::RunId retry = store.add_attempt(c1.run_ids[2]);
    store.mark_run_started(retry, devices("M01", "1.0.0"));
    complete(store, retry, 90, 4);
    store.set_campaign_status(c1.id, db::CampaignStatus::kComplete, "");

    set_day(4, 10);
    const std::vector<db::NewRun> april = {rotation("rate-90", 90), rotation("rate-270", 270)};
    const db::CreatedCampaign c2 = store.create_campaign({.name = "it's; 100%",
                                                          .sequence_path = "/lab/seq/fast.toml",
                                                          .sequence_text = "b",
                                                          .program_version = "t"},
                                                         april);
    store.mark_run_started(c2.run_ids[0], devices("M_1", "1.1.0"));
    complete(store, c2.run_ids[0], 90, 5);
    store.mark_run_started(c2.run_ids[1], devices("M_1", "1.1.0"));
    complete(store, c2.run_ids[1], 270, 6, /*settled=*/false);
    store.set_campaign_status(c2.id, db::CampaignStatus::kComplete, "");

    set_day(5, 20);
    const std::vector<db::NewRun> rest = {
        db::NewRun{.name = "allan", .kind = db::RunKind::kStatic, .record_s = 3600.0}};
    const db::CreatedCampaign c3 =
        store.create_campaign({.name = "static",
                               .sequence_path = "sequences/allan-static.toml",
                               .sequence_text = "c",
                               .program_version = "t"},
                              rest);
    store.mark_run_started(c3.run_ids[0], devices("M01", "1.1.0"));
    record(store, c3.run_ids[0]);
  }

  std::filesystem::path dir_;
  std::filesystem::path path_;
  std::chrono::system_clock::time_point now_{};
};

/// A fixture whose suite shares one ResultsTestDb (built once per suite) and gives each test its
/// own Store on it.
class SharedResultsDbTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { db_ = new ResultsTestDb(); }
  static void TearDownTestSuite() {
    delete db_;
    db_ = nullptr;
  }
  void SetUp() override { store_.emplace(db_->path()); }

  /// Index of the column called `name` (a test failure when there is none).
  static std::size_t column(const io::ResultTable& t, const std::string& name) {
    for (std::size_t i = 0; i < t.columns().size(); ++i) {
      if (t.columns()[i].name == name) return i;
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }

  inline static ResultsTestDb* db_ = nullptr;
  std::optional<db::Store> store_;
};

}  // namespace imurig::results::test
