// The host log of a run survives the database losslessly: the truth reconstructed from the stored
// log equals the one reconstructed from the live capture, bit for bit.
#include <gtest/gtest.h>

#include "db/store.hpp"
#include "rig/analysis/truth_reconstruction.hpp"
#include "rig/campaign/capture_log.hpp"
#include "rig/module/recording_decoder.hpp"
#include "tests/rig/campaign/sim_rig_fixture.hpp"

namespace imurig::campaign {
namespace {

TEST(RigLog, RoundTripThroughTheStoreReproducesTheTruthExactly) {
  testing::SimRigFixture f("riglog", testing::disturbed_rig_config("riglog", 4));
  const seq::Campaign campaign =
      testing::one_run_campaign("riglog", seq::Phase::rotate_for(90.0, 10.0), 10.0, 40.0);
  const RunCapture capture = f.record(campaign);
  ASSERT_FALSE(capture.fault);
  const std::vector<std::uint8_t> log = encode_rig_log(capture);
  // About 16 bytes per read-back: compact enough to keep with every run.
  EXPECT_LT(log.size(), 40 * capture.readbacks.size() + 4096);

  const auto dir = testing::fresh_dir("riglog_db");
  db::Store store(dir / "rig.db");
  const auto created = store.create_campaign(
      db::NewCampaign{.name = "riglog", .program_version = "test"},
      std::vector<db::NewRun>{db::NewRun{.name = "riglog", .record_s = 40.0}});
  const db::RunId run = created.run_ids.at(0);
  store.mark_run_started(run, {});
  store.store_recording(run, db::NewRecording{.bytes = capture.recording,
                                              .expected_crc32c = capture.info.crc32c,
                                              .rig_log = log,
                                              .rig_log_format = std::string(kRigLogFormat)});
  const auto stored = store.load_rig_log(run);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->format, kRigLogFormat);
  const RunCapture back = decode_rig_log(stored->bytes);
  ASSERT_EQ(back.readbacks.size(), capture.readbacks.size());
  for (std::size_t i = 0; i < back.readbacks.size(); ++i) {
    EXPECT_EQ(back.readbacks[i].microsteps, capture.readbacks[i].microsteps);
    EXPECT_EQ(back.readbacks[i].t_host, capture.readbacks[i].t_host);
    EXPECT_EQ(back.readbacks[i].uncertainty, capture.readbacks[i].uncertainty);
  }
  EXPECT_EQ(back.phases.size(), capture.phases.size());
  EXPECT_EQ(back.clock.offset_us, capture.clock.offset_us);
  EXPECT_EQ(back.clock.rate, capture.clock.rate);

  const auto rec = module::decode_recording(store.load_recording(run)->bytes);
  const auto a = analysis::reconstruct_truth(capture, rec.imu);
  const auto b = analysis::reconstruct_truth(back, rec.imu);
  ASSERT_EQ(a.series.size(), b.series.size());
  for (std::size_t i = 0; i < a.series.size(); ++i) {
    ASSERT_EQ(a.series[i].q_wb.coeffs(), b.series[i].q_wb.coeffs()) << i;
  }
  EXPECT_TRUE(store.check_invariants().empty());
}

TEST(RigLog, GarbageIsRefusedWithTheReason) {
  const std::vector<std::uint8_t> junk{1, 2, 3};
  EXPECT_THROW(decode_rig_log(junk), std::invalid_argument);
  const auto other = nlohmann::json::to_cbor(nlohmann::json{{"format", "something/9"}});
  try {
    decode_rig_log(other);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("something/9"), std::string::npos);
  }
}

}  // namespace
}  // namespace imurig::campaign
