// The lean static-record generator against the full simulated run: the same sensor model, so
// the same samples bit for bit.
#include <gtest/gtest.h>

#include <stdexcept>

#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"
#include "rig/sim/static_record.hpp"
#include "rig/sim/table_profile.hpp"

namespace imurig::sim {
namespace {

void expect_same(const std::vector<TriadSample>& a, const std::vector<TriadSample>& b,
                 const char* sensor) {
  ASSERT_EQ(a.size(), b.size()) << sensor;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].t_ns, b[i].t_ns) << sensor << " " << i;
    ASSERT_EQ(a[i].v, b[i].v) << sensor << " " << i;
  }
}

TEST(StaticRecord, SameAsSimulatedRunAtRest) {
  for (SimProfile profile : {SimProfile::kPaper, SimProfile::kRealistic}) {
    SimConfig config = make_sim_config(profile);
    config.record_s = 30.0;
    const ScriptedProfile rest({ProfilePhase::rest(30.0)});
    const SimulatedRun run = simulate_run(config, rest, 77);
    const ImuRecording rec = simulate_static_record(config, 30.0, 77);
    expect_same(rec.gyr, run.recording.gyr, "gyro");
    expect_same(rec.acc, run.recording.acc, "acc");
    expect_same(rec.mag, run.recording.mag, "mag");
    EXPECT_EQ(rec.gyr.size(), 3000u);
    EXPECT_FALSE(rec.mag.empty());
  }
}

TEST(StaticRecord, SevenHoursAndOptions) {
  SimConfig config = make_sim_config(SimProfile::kPaper);
  config.imu.mag.enabled = false;
  const ImuRecording rec = simulate_static_record(config, 7.0 * 3600.0, 1);
  EXPECT_EQ(rec.gyr.size(), 2'520'000u);
  EXPECT_EQ(rec.acc.size(), 2'520'000u);
  EXPECT_TRUE(rec.mag.empty());
  EXPECT_EQ(rec.gyr.back().t_ns, 25'199'990'000'000);
  // At rest, chip up: the accelerometer reads +g on z.
  EXPECT_NEAR(rec.acc[1000].v.z(), kGravity, 0.1);
  EXPECT_THROW(simulate_static_record(config, 0.0, 1), std::invalid_argument);
  EXPECT_THROW(simulate_static_record(config, 2e6, 1), std::invalid_argument);
}

}  // namespace
}  // namespace imurig::sim
