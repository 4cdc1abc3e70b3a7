// `rig import REC.csv --truth TRUTH.csv --analyze` with a truth in the attitude layout
// (t_s,qw,qx,qy,qz[,moving], BROAD's): the run is stored with its truth, every estimator is scored
// with BROAD's metric, the scores are queryable as metrics and equal `rig estimate --truth`'s for
// the same estimator bit for bit; bad truths are refused naming the file and nothing is stored.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "rig/io/recording_csv.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig {
namespace {

namespace fs = std::filesystem;
using ::imurig::test::RigResult;
using ::imurig::test::run_rig;

// 20 s rest, then 90 °/s about the table axis, at 100 Hz with a 25 Hz magnetometer; the truth is
// a 50 Hz "optical" series 0.4 ms off the gyro clock with an occluded stretch, moving = 1 in
// the rotation phase.
struct AttitudeFixture {
  fs::path dir = test::fresh_scratch_dir("rig_cli_import_attitude");  // mkdtemp: ours alone
  fs::path recording = dir / "trial.csv";
  fs::path truth = dir / "trial_truth.csv";
  fs::path db = dir / "results.db";

  AttitudeFixture() {
    sim::SimConfig config = sim::make_sim_config(sim::SimProfile::kPaper);
    config.record_s = 50.0;
    config.world.radius_m = 0.0;
    // Magnetic north as the truth's north (as BROAD's truth is): `rig estimate` builds its world
    // frame from the field it sees at rest, B0 = [|B_h|, 0, B_v].
    config.world.b0_world_uT = Vec3(std::hypot(5.0, 8.0), 0.0, 18.5);
    const sim::ScriptedProfile profile(
        {sim::ProfilePhase::rest(20.0), sim::ProfilePhase::revolutions_at(kPi / 2, 7.0)},
        config.table_accel_rad_s2);
    const sim::SimulatedRun run = sim::simulate_run(config, profile, 3);
    ImuRecording rec;
    for (int i = 0; i < 4900; ++i) {
      const double t = 0.01 * i;
      const sim::WorldState w = run.truth_at_world(t);
      rec.gyr.push_back({s_to_ns(t), w.omega_b});
      rec.acc.push_back({s_to_ns(t), w.specific_force_b});
      if (i % 4 == 0) rec.mag.push_back({s_to_ns(t), w.field_b_uT});
    }
    io::write_recording_csv(recording, rec);
    std::ofstream out(truth);
    out.precision(17);
    out << "t_s,qw,qx,qy,qz,moving\n";
    for (int k = 0; k < 2440; ++k) {
      const double t = 0.02 * k + 0.0004;
      const sim::WorldState w = run.truth_at_world(t);
      const int moving = t > 20.5 ? 1 : 0;
      if (k >= 1500 && k < 1510) {
        out << t << ",nan,nan,nan,nan," << moving << "\n";
        continue;
      }
      out << t << "," << w.q_wb.w() << "," << w.q_wb.x() << "," << w.q_wb.y() << "," << w.q_wb.z()
          << "," << moving << "\n";
    }
  }
  ~AttitudeFixture() { fs::remove_all(dir); }
};

nlohmann::json rcf_aligned_row(const nlohmann::json& rows) {
  for (const nlohmann::json& r : rows) {
    if (r["estimator"] == "rcf" && r["init"] == "aligned") return r;
  }
  ADD_FAILURE() << "no rcf aligned row in " << rows.dump();
  return {};
}

TEST(CliImportAttitude, StoresBroadScoresEqualToRigEstimate) {
  const AttitudeFixture f;
  const RigResult imported =
      run_rig("import " + f.recording.string() + " --truth " + f.truth.string() +
              " --analyze --db " + f.db.string() + " --format json");
  ASSERT_EQ(imported.exit_code, 0) << imported.output;
  const nlohmann::json record = nlohmann::json::parse(imported.out);
  EXPECT_EQ(record["status"], "complete");
  EXPECT_TRUE(record["truth"].get<bool>());
  EXPECT_GE(record["analyses"].get<int>(), 10);

  const RigResult query = run_rig("query results --db " + f.db.string() +
                                  " --metric broad_total_rmse_deg --metric broad_heading_rmse_deg "
                                  "--metric broad_scored_samples --format json");
  ASSERT_EQ(query.exit_code, 0) << query.output;
  const nlohmann::json stored = rcf_aligned_row(nlohmann::json::parse(query.out));

  const RigResult estimate =
      run_rig("estimate --input " + f.recording.string() + " --estimator rcf --output " +
              (f.dir / "q.csv").string() + " --truth " + f.truth.string() + " --format json");
  ASSERT_EQ(estimate.exit_code, 0) << estimate.output;
  nlohmann::json printed = nlohmann::json::object();
  for (const nlohmann::json& r : nlohmann::json::parse(estimate.out))
    printed[r["field"]] = r["value"];

  EXPECT_EQ(stored["broad_total_rmse_deg"].get<double>(), printed["total_deg"].get<double>());
  EXPECT_EQ(stored["broad_heading_rmse_deg"].get<double>(), printed["heading_deg"].get<double>());
  EXPECT_EQ(stored["broad_scored_samples"].get<double>(), printed["scored_samples"].get<double>());
  // 2440 rows, 10 occluded, the moving ones from 20.5 s: every one finds a gyro sample in 1 ms.
  EXPECT_EQ(stored["broad_scored_samples"].get<double>(), 2440.0 - 1025.0 - 10.0);
  EXPECT_LT(stored["broad_total_rmse_deg"].get<double>(), 1.0);  // noise-free turntable motion

  // The same scores again from `rig analyze` on the stored run: a new analysis beside the old.
  const RigResult again = run_rig("analyze last --db " + f.db.string());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  const RigResult requery = run_rig("query results --db " + f.db.string() +
                                    " --estimator rcf --init aligned --metric "
                                    "broad_total_rmse_deg --format json");
  ASSERT_EQ(requery.exit_code, 0) << requery.output;
  EXPECT_EQ(rcf_aligned_row(nlohmann::json::parse(requery.out))["broad_total_rmse_deg"],
            stored["broad_total_rmse_deg"]);
}

TEST(CliImportAttitude, RefusesATruthWithoutUsableRowsNamingTheFile) {
  const AttitudeFixture f;
  const fs::path occluded = f.dir / "occluded_truth.csv";
  std::ofstream(occluded)
      << "t_s,qw,qx,qy,qz,moving\n0.5,nan,nan,nan,nan,1\n1.5,nan,nan,nan,nan,1\n";
  RigResult r = run_rig("import " + f.recording.string() + " --truth " + occluded.string() +
                        " --analyze --db " + f.db.string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.err.find(occluded.string() + ": every row's quaternion is nan"), std::string::npos)
      << r.err;
  const fs::path late = f.dir / "late_truth.csv";
  std::ofstream(late) << "t_s,qw,qx,qy,qz\n1000,1,0,0,0\n1001,1,0,0,0\n";
  r = run_rig("import " + f.recording.string() + " --truth " + late.string() + " --analyze --db " +
              f.db.string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.err.find("no truth row with a finite quaternion lies within"), std::string::npos)
      << r.err;
  const fs::path bad = f.dir / "bad_truth.csv";
  std::ofstream(bad) << "t_s,qw,qx,qy,qz\n0.5,1,0,0,0\n0.6,1,x,0,0\n";
  r = run_rig("import " + f.recording.string() + " --truth " + bad.string() + " --analyze --db " +
              f.db.string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.err.find(bad.string() + ":3"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(f.db)) << "a refused import stores nothing";
}

}  // namespace
}  // namespace imurig
