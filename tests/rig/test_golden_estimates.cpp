// Golden outputs of every estimator on the simulator's golden scenario (20 s: 5 s rest, then
// 90 °/s; seed 1, `paper` profile; its registers are pinned bit-exact by SimRun.GoldenPaperSeed1).
// Estimates must match the committed files to 1e-12, so any numerical change to a filter shows
// up in review as a changed golden file. IMURIG_UPDATE_GOLDEN=1 rewrites them.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "estimators/registry.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "rig/io/recording_csv.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"

namespace imurig {
namespace {

std::vector<std::vector<double>> parse_numbers(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> row;
    const char* p = line.data();
    const char* end = line.data() + line.size();
    while (p < end) {
      double v = 0.0;
      const auto r = std::from_chars(p, end, v);
      if (r.ec != std::errc()) break;
      row.push_back(v);
      p = r.ptr + (r.ptr < end ? 1 : 0);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

class GoldenEstimates : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenEstimates, MatchCommittedOutputTo1e12) {
  sim::SimConfig cfg = sim::make_sim_config(sim::SimProfile::kPaper);
  cfg.record_s = 20.0;
  const sim::ScriptedProfile profile(
      {sim::ProfilePhase::rest(5.0), sim::ProfilePhase::rotate_for(kPi / 2, 15.0)},
      180.0 * kDegToRad);
  const sim::SimulatedRun run = sim::simulate_run(cfg, profile, 1);
  est::EstimatorSetup setup;
  setup.b0_world_uT = cfg.world.b0_world_uT;
  const analysis::EstimatorRun result =
      analysis::run_estimator(run.recording, GetParam(), est::InitMode::kAligned, setup, 5.0);
  const std::string text = io::format_estimates_csv(result.estimates, io::OutputFrame::kNed);

  const std::filesystem::path path =
      std::filesystem::path(IMURIG_TEST_DATA_DIR) / "golden" / ("estimates_" + GetParam() + ".csv");
  const char* update = std::getenv("IMURIG_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    std::ofstream(path, std::ios::binary) << text;
    GTEST_SKIP() << "golden file rewritten: " << path;
  }
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in.good()) << "missing " << path << " (run with IMURIG_UPDATE_GOLDEN=1)";
  std::stringstream golden;
  golden << in.rdbuf();
  const auto expected = parse_numbers(golden.str());
  const auto actual = parse_numbers(text);
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t r = 0; r < actual.size(); ++r) {
    ASSERT_EQ(actual[r].size(), expected[r].size()) << "row " << r;
    for (std::size_t c = 0; c < actual[r].size(); ++c) {
      ASSERT_NEAR(actual[r][c], expected[r][c], 1e-12)
          << path.filename() << " line " << r + 2 << " column " << c + 1;
    }
  }
}

// rcf has no golden file: its regression test is the accuracy test on the real BROAD trials
// (tests/estimators/test_broad_accuracy.cpp), and one more 0.3 MB file would take tests/data past
// its 15 MB budget (docs/development.md).
std::vector<std::string> names() {
  std::vector<std::string> out;
  for (std::string_view n : est::estimator_names()) {
    if (n != "rcf") out.emplace_back(n);
  }
  return out;
}

std::string test_name(const ::testing::TestParamInfo<std::string>& param) {
  std::string s = param.param;
  for (char& c : s) c = (c == '-') ? '_' : c;
  return s;
}

INSTANTIATE_TEST_SUITE_P(AllEstimators, GoldenEstimates, ::testing::ValuesIn(names()), test_name);

}  // namespace
}  // namespace imurig
