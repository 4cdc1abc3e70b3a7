#include "rig/results/scale_database.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "db/metric_rows.hpp"
#include "db/store.hpp"
#include "estimators/registry.hpp"
#include "firmware-protocol/recording_writer.hpp"
#include "rig/common/version.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::results {
namespace {

// The paper's Table 4 rates and repeated slots cycle through them (5 rates × 20 per campaign).
constexpr double kRatesDps[] = {18.0, 36.0, 90.0, 180.0, 270.0};
constexpr int kModules = 10;
constexpr const char* kFirmware[] = {"1.0.0", "1.1.0", "1.2.0"};

// Typical total attitude error at 18 °/s (deg) per estimator, and how it grows with rate: the
// ordering of the paper's Table 5 (ESKF best, DCF worst at high rates).
struct ErrorModel {
  double base_deg;
  double per_90dps;  // relative growth per 90 °/s
};
ErrorModel model_of(std::string_view estimator) {
  if (estimator == "dcf") return {1.6, 1.8};
  if (estimator == "pcf") return {1.2, 0.9};
  if (estimator == "eskf") return {0.45, 0.5};
  if (estimator == "eskf-adaptive") return {0.40, 0.3};
  return {0.42, 0.35};  // eskf-lever
}

std::vector<std::uint8_t> rest_recording(std::uint32_t recording_id, double record_s,
                                         sim::NormalGenerator& rng) {
  std::vector<std::uint8_t> pool(8 * fw::rec::kBlockSize);
  fw::rec::RecordingWriter writer(pool);
  fw::rec::RecordingHeader header;
  header.recording_id = recording_id;
  header.firmware = {1, 2, 0};
  header.sensor = {0xA0, 0xFB, 0x32, 0x0F, 0x0311, 0x15};
  header.start_time_us = 1'000'000;
  header.duration_ms = static_cast<std::uint32_t>(record_s * 1000.0);
  header.name.assign(fmt::format("S{:07d}", recording_id));
  if (!writer.begin(header)) throw std::logic_error("scale database: recording header refused");
  std::vector<std::uint8_t> file;
  auto drain = [&] {
    for (auto b = writer.front_block(); !b.empty(); b = writer.front_block()) {
      file.insert(file.end(), b.begin(), b.end());
      writer.pop_block();
    }
  };
  auto counts = [&](double mean, double sigma) {
    return static_cast<std::int16_t>(std::lround(rng.normal(mean, sigma)));
  };
  const auto samples = static_cast<std::uint32_t>(record_s * 100.0);
  for (std::uint32_t k = 0; k < samples; ++k) {
    fw::rec::ImuRecord imu;
    imu.tick = 1'000'000u + k * 10'000u;
    // BNO055 counts at rest: gyro 16 LSB/(°/s), accelerometer 100 LSB/(m/s²), field 16 LSB/µT.
    imu.gyr = {counts(0.0, 1.2), counts(0.0, 1.2), counts(0.0, 1.2)};
    imu.acc = {counts(0.0, 3.0), counts(0.0, 3.0), counts(-981.0, 3.0)};
    writer.add(imu);
    if (k % 4 == 0) {
      fw::rec::MagRecord mag;
      mag.tick = imu.tick;
      mag.mag = {counts(320.0, 6.0), counts(0.0, 6.0), counts(700.0, 6.0)};
      writer.add(mag);
    }
    drain();
  }
  while (!writer.finish()) drain();
  drain();
  return file;
}

est::RunMetrics drawn_metrics(std::string_view estimator, bool aligned, double rate_dps,
                              double firmware_factor, sim::NormalGenerator& rng) {
  const ErrorModel m = model_of(estimator);
  const double scatter = std::exp(rng.normal(0.0, 0.2));
  const double total = m.base_deg * (1.0 + m.per_90dps * std::abs(rate_dps) / 90.0) *
                       firmware_factor * scatter * (aligned ? 0.8 : 1.0);
  est::RunMetrics r;
  r.samples = 12'000;
  r.motion_samples = 6'000;
  r.late_samples = 3'000;
  // q RMSE ≈ half the angle in radians per affected component (small-angle quaternion).
  const double q = total * kDegToRad / 2.0;
  r.quat_component_rmse_wxyz = Eigen::Vector4d(q * q / 2.0, q * 0.3 * std::exp(rng.normal(0, 0.2)),
                                               q * 0.3 * std::exp(rng.normal(0, 0.2)),
                                               q * 0.9 * std::exp(rng.normal(0, 0.2)));
  r.gyro_bias_rmse_rad_s = Vec3::Constant(2e-3 * scatter * (1.0 + std::abs(rate_dps) / 180.0));
  r.total_error_rmse_deg = total;
  r.total_error_motion_rmse_deg = total * 1.3;
  r.total_error_late_rmse_deg = total * 0.6;
  r.heading_error_rmse_deg = total * 0.9;
  r.heading_error_motion_rmse_deg = total * 1.2;
  r.heading_error_late_rmse_deg = total * 0.55;
  r.inclination_error_rmse_deg = total * 0.4;
  r.inclination_error_motion_rmse_deg = total * 0.5;
  r.inclination_error_late_rmse_deg = total * 0.3;
  r.total_error_max_deg = total * 3.0;
  r.total_error_final_deg = total * 0.5;
  r.yaw_error_rmse_deg = total * 0.9;
  r.pitch_error_rmse_deg = total * 0.3;
  r.settling_status = est::SettlingStatus::kSettled;
  r.settling_time_s = 2.0 * scatter;
  r.motion_end_time_s = 150.0;
  return r;
}

}  // namespace

ScaleDatabaseReport generate_scale_database(const std::filesystem::path& path,
                                            const ScaleDatabaseOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (o.runs < 1) throw std::invalid_argument("--runs must be at least 1");
  if (o.runs_per_campaign < 1)
    throw std::invalid_argument("--runs-per-campaign must be at least 1");
  if (!(o.raw_fraction >= 0.0 && o.raw_fraction <= 1.0)) {
    throw std::invalid_argument("--raw-fraction must be in [0, 1]");
  }
  if (!(o.failure_fraction >= 0.0 && o.failure_fraction < 0.5)) {
    throw std::invalid_argument("--failure-fraction must be in [0, 0.5)");
  }
  if (std::filesystem::exists(path)) {
    throw std::runtime_error(path.string() + ": exists; rig db generate writes a new file only");
  }
  // Wall times advance on a virtual clock from 2026-01-01: one campaign every few days, so
  // time-range queries select realistic slices.
  auto now = std::chrono::system_clock::time_point(std::chrono::seconds(1'767'225'600));
  db::StoreOptions store_options;
  store_options.open.synchronous = "OFF";
  store_options.clock = [&now] { return now; };
  db::Store store(path, store_options);

  sim::NormalGenerator rng(sim::derive_seed(o.seed, 0x5CA1E));
  const std::vector<std::uint8_t> pruned_bytes = rest_recording(0, 1.0, rng);
  const auto names = est::estimator_names();
  const auto campaigns =
      (o.runs + o.runs_per_campaign - 1) / o.runs_per_campaign;  // last one may be shorter
  const auto raw_every =
      o.raw_fraction > 0.0 ? std::max<std::int64_t>(1, std::llround(1.0 / o.raw_fraction)) : 0;

  ScaleDatabaseReport report;
  std::vector<db::RunId> pruned;
  std::int64_t recorded = 0;  // recordings stored so far
  std::int64_t attempts_left = o.runs;
  for (std::int64_t ci = 0; ci < campaigns && attempts_left > 0; ++ci) {
    const int firmware = static_cast<int>(ci * 3 / campaigns);  // upgrades over the year
    const double firmware_factor = 1.0 - 0.08 * firmware;
    const std::string module = fmt::format("HZDR-M{:02d}", 1 + ci % kModules);
    db::NewCampaign c;
    c.name = fmt::format("scale-{:03d}", ci + 1);
    c.operator_name = ci % 2 ? "lab-b" : "lab-a";
    c.notes =
        "synthetic: generated by `rig db generate` for query benchmarks; metrics are drawn "
        "from a model, not measured";
    c.rig_kind = db::RigKind::kSimulation;
    c.sequence_path = fmt::format("sequences/scale-{}.toml", ci % 4);
    c.sequence_text = fmt::format("# synthetic sequence {} of the scale database\n", ci % 4);
    c.rig_config = {{"synthetic", true}, {"generator_seed", o.seed}};
    c.program_version = imurig::program_version() + " rig db generate";
    c.id_seed = sim::derive_seed(o.seed, static_cast<std::uint64_t>(ci));
    const std::int64_t slots = std::min(o.runs_per_campaign, attempts_left);
    std::vector<db::NewRun> runs;
    for (std::int64_t s = 0; s < slots; ++s) {
      const double rate = kRatesDps[s % std::size(kRatesDps)];
      runs.push_back({.name = fmt::format("rate-{:g}", rate),
                      .rate_dps = rate,
                      .revolutions = std::nullopt,
                      .record_s = 180.0,
                      .seed = sim::derive_seed(o.seed, static_cast<std::uint64_t>(ci * 1000 + s))});
    }
    const db::CreatedCampaign created = store.create_campaign(c, runs);
    ++report.campaigns;
    for (std::int64_t s = 0; s < slots && attempts_left > 0; ++s) {
      db::RunId run = created.run_ids[static_cast<std::size_t>(s)];
      const double rate = runs[static_cast<std::size_t>(s)].rate_dps;
      while (true) {
        --attempts_left;
        ++report.runs;
        now += std::chrono::seconds(240);
        store.mark_run_started(run, {.turntable_id = "X-RST120AK-E03 #51234",
                                     .turntable_firmware = "7.38",
                                     .module_serial = module,
                                     .module_firmware = kFirmware[firmware],
                                     .sensor_firmware = "0311",
                                     .details = nlohmann::json::object()});
        const bool fails = attempts_left > 0 && rng.uniform() < o.failure_fraction;
        if (fails) {
          store.mark_run_failed(run, "stage: stalled (FF ST) during the motion phase");
          ++report.failed_runs;
          run = store.add_attempt(run);
          continue;
        }
        ++recorded;
        const bool keep_raw = raw_every > 0 && (recorded % raw_every) == 0;
        const std::vector<std::uint8_t> bytes =
            keep_raw ? rest_recording(static_cast<std::uint32_t>(report.runs), o.raw_record_s, rng)
                     : std::vector<std::uint8_t>{};
        store.store_recording(run, {.bytes = keep_raw ? bytes : pruned_bytes,
                                    .format_version = 1,
                                    .source = db::RecordingSource::kSimulation,
                                    .file_name = fmt::format("S{:07d}.BIN", report.runs)});
        if (keep_raw) {
          ++report.raw_recordings;
        } else {
          pruned.push_back(run);
        }
        const db::TruthId truth =
            store.store_truth(run, {.method = "synthetic", .program_version = c.program_version});
        for (std::string_view name : names) {
          for (const bool aligned : {false, true}) {
            const est::RunMetrics m = drawn_metrics(name, aligned, rate, firmware_factor, rng);
            db::NewAnalysis a;
            a.truth_id = truth;
            a.estimator = std::string(name);
            a.init_mode = aligned ? "aligned" : "paper";
            a.params_fingerprint = est::params_fingerprint(name);
            a.program_version = c.program_version;
            a.metrics = db::metric_rows(m);
            report.metrics += static_cast<std::int64_t>(a.metrics.size());
            store.store_analysis(run, a);
            ++report.analyses;
          }
        }
        now += std::chrono::seconds(200);  // the run's record and analysis time
        store.mark_run_complete(run);
        break;
      }
    }
    store.set_campaign_status(created.id, db::CampaignStatus::kComplete, "");
  }
  // Old raw data pruned as a lab does: size and CRC stay, the bytes go.
  {
    db::Transaction tx(store.database());
    db::Statement st(store.database(),
                     "UPDATE recordings SET bytes = NULL, pruned_at = ? WHERE run_id = ?");
    const std::string when = db::format_wall_time(now);
    for (const db::RunId id : pruned) {
      st.bind_text(1, when).bind_int(2, id);
      st.run();
      st.reset();
    }
    tx.commit();
  }
  store.database().exec("PRAGMA wal_checkpoint(TRUNCATE); VACUUM;");
  report.file_bytes = std::filesystem::file_size(path);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace imurig::results
