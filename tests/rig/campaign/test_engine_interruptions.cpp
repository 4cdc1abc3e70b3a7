// Interruptions (Ctrl+C once / twice, stop, abort) and bad input before anything moves
// (docs/campaign.md, "Failures, interruptions, resume").
#include <gtest/gtest.h>

#include "rig/sim/module/simulated_module.hpp"
#include "tests/rig/campaign/campaign_test_support.hpp"

namespace imurig::campaign {
namespace {

using testing::read_text;
using testing::shipped;

// Presses "Ctrl+C" (or asks for another interruption) once the named phase of the first attempt
// has run for a while.
class Operator final : public EngineSubscriber {
 public:
  Operator(rig::EventLoop& loop, CampaignEngine& engine, int presses, int at_phase)
      : engine_(engine), timer_(loop), presses_(presses), at_phase_(at_phase) {}
  void on_event(const EngineEvent& e) override {
    if (e.kind == EngineEvent::Kind::kPhase && e.attempt == 1 &&
        e.detail.value("index", 0) == at_phase_) {
      timer_.expires_after(std::chrono::seconds(3));
      timer_.async_wait([this](const boost::system::error_code& ec) {
        if (ec) return;
        for (int i = 0; i < presses_; ++i) engine_.interrupts().press();
      });
    }
  }

 private:
  CampaignEngine& engine_;
  rig::Timer timer_;
  int presses_;
  int at_phase_;
};

struct Interrupted {
  std::unique_ptr<db::Store> store;
  CampaignOutcome first;
  CampaignOutcome resumed;
  bool table_busy_after = true;
  bool module_recording_after = true;
};

Interrupted interrupt_and_resume(const std::string& name, int presses) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("imurig_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Interrupted out;
  out.store = std::make_unique<db::Store>(dir / "rig.db");
  const std::string text = read_text(shipped("smoke.toml"));
  SimSessionConfig sim;
  sim.storage_dir = dir / "sd";
  SimSession session(sim);
  EngineConfig config = session.engine_config();
  config.analysis = testing::fast_analysis();
  auto engine = session.make_engine(*out.store, config);
  Operator op(session.loop(), *engine, presses, 2);  // during the rotation
  engine->subscribe(op);
  out.first = engine->run(seq::parse_campaign_string(text, "smoke.toml"), text, "smoke.toml");
  out.table_busy_after = session.rig().stage_sim().busy();
  out.module_recording_after =
      session.rig().module_sim().status().state == fw::ModuleState::kRecording;
  engine->interrupts().clear();
  out.resumed = engine->resume(out.first.campaign);
  return out;
}

TEST(EngineInterruptions, CtrlCOnceClosesTheRunKeepsItsDataPausesAndResumeRedoesIt) {
  auto r = interrupt_and_resume("engine_ctrlc", 1);
  EXPECT_EQ(r.first.status, db::CampaignStatus::kPaused) << r.first.reason;
  EXPECT_FALSE(r.table_busy_after);
  EXPECT_FALSE(r.module_recording_after);
  EXPECT_EQ(r.resumed.status, db::CampaignStatus::kComplete) << r.resumed.reason;
  const auto runs = r.store->runs_of_campaign(r.first.campaign);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].status, db::RunStatus::kInterrupted);
  EXPECT_NE(runs[0].exit_reason.find("interrupted by the operator"), std::string::npos);
  EXPECT_TRUE(r.store->load_recording(runs[0].id)) << "the interrupted run's data is kept";
  EXPECT_EQ(runs[1].attempt, 2);
  EXPECT_EQ(runs[1].status, db::RunStatus::kComplete);
  // The interruption is recorded with its time, kind and reason.
  bool found = false;
  for (const auto& e : r.store->events_of_campaign(r.first.campaign)) {
    if (e.kind == "interrupt") {
      found = true;
      EXPECT_TRUE(e.rig_time_ns.has_value());
      EXPECT_FALSE(e.reason.empty());
    }
  }
  EXPECT_TRUE(found);
  EXPECT_TRUE(r.store->check_invariants().empty());
}

TEST(EngineInterruptions, CtrlCTwiceIsAnEmergencyStop) {
  auto r = interrupt_and_resume("engine_estop", 2);
  EXPECT_EQ(r.first.status, db::CampaignStatus::kPaused);
  EXPECT_EQ(r.first.reason, "emergency stop");
  EXPECT_FALSE(r.table_busy_after);
  EXPECT_FALSE(r.module_recording_after);
  const auto runs = r.store->runs_of_campaign(r.first.campaign);
  ASSERT_GE(runs.size(), 1u);
  EXPECT_NE(runs[0].exit_reason.find("emergency stop"), std::string::npos) << runs[0].exit_reason;
  EXPECT_EQ(r.resumed.status, db::CampaignStatus::kComplete);
}

TEST(EngineBadInput, AMissingTurntableIsACleanErrorBeforeAnythingMoves) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "imurig_engine_missing";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  db::Store store(dir / "rig.db");
  SimSessionConfig sim;
  sim.storage_dir = dir / "sd";
  SimSession session(sim);
  session.rig().stage_pipe().lose_link(std::chrono::hours(1));  // unplugged
  auto engine = session.make_engine(store, session.engine_config());
  const std::string text = read_text(shipped("smoke.toml"));
  try {
    engine->run(seq::parse_campaign_string(text, "smoke.toml"), text, "smoke.toml");
    FAIL();
  } catch (const EngineError& e) {
    EXPECT_NE(std::string(e.what()).find("turntable"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sim:turntable"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(store.campaigns().empty()) << "nothing is stored for a campaign that never started";
  EXPECT_EQ(session.rig().stage_sim().executed().size(), 0u) << "nothing moved";
}

TEST(EngineBadInput, AModuleOnTheTurntablesPortIsRefused) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "imurig_engine_wrong_kind";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  db::Store store(dir / "rig.db");
  SimSessionConfig sim;
  sim.storage_dir = dir / "sd";
  SimSession session(sim);
  // A second module where the turntable should be.
  rig::PipeConfig pc;
  pc.name = "ttyUSB0";
  rig::MemoryPipe pipe(session.loop(), pc);
  sim::SimulatedModuleConfig mc;
  mc.storage_dir = dir / "sd2";
  sim::SimulatedModule other(session.loop(), pipe.device_end(), mc);
  other.start();
  session.loop().run_for(std::chrono::seconds(2));
  auto host = pipe.host_end();
  rig::zaber::ZaberDriver wrong(session.loop(), *host);
  CampaignEngine engine(session.loop(), wrong, session.rig().module(), store,
                        session.engine_config());
  const std::string text = read_text(shipped("smoke.toml"));
  try {
    engine.run(seq::parse_campaign_string(text, "smoke.toml"), text, "smoke.toml");
    FAIL();
  } catch (const EngineError& e) {
    EXPECT_NE(std::string(e.what()).find("sim:ttyUSB0"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(store.campaigns().empty());
}

}  // namespace
}  // namespace imurig::campaign
