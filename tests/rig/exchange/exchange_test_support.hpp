// Shared helpers of the exchange tests: a temporary directory per test, file reading, and the
// metrics of a run's analyses keyed by estimator × init mode for exact comparison.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "db/store.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig::exchange::testing {

namespace fs = std::filesystem;

using ::imurig::test::slurp;

inline fs::path fresh_dir(const std::string& tag) {
  const fs::path d =
      fs::temp_directory_path() / ("imurig_exchange_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline void spit(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

using MetricsByAnalysis =
    std::map<std::pair<std::string, std::string>, std::vector<db::MetricValue>>;

inline MetricsByAnalysis metrics_of(db::Store& store, db::RunId run) {
  MetricsByAnalysis out;
  for (const db::AnalysisRecord& a : store.load_analyses(run)) {
    out[{a.estimator, a.init_mode}] = a.metrics;
  }
  return out;
}

inline std::int64_t count_rows(db::Store& store, const std::string& table) {
  db::Statement st(store.database(), "SELECT count(*) FROM " + table);
  st.step();
  return st.column_int(0);
}

}  // namespace imurig::exchange::testing
