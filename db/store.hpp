// The results database as the campaign engine, the analysis pipeline and the importers use it.
// Each writer is one completed stage and one transaction (BEGIN IMMEDIATE ... COMMIT): a process
// killed at any instant leaves either the whole stage or none of it, so a run's status always
// tells the truth about what is stored (recorded ⇔ its recording row exists with a matching
// CRC; analysed ⇒ an analysis or noise model exists; an analysis is never without all its
// metrics). Every status change also writes a 'status' event in the same transaction.
//
// Crash points (db/crash_point.hpp) sit in every stage: "db.<stage>.begin" (after BEGIN),
// "db.<stage>.before_commit", "db.<stage>.after_commit", plus the mid-stage points listed in
// store_crash_points(); db/README.md documents them.
//
// Not thread-safe: one Store per thread (SQLite's WAL lets several processes share the file).
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "db/migrations.hpp"
#include "db/records.hpp"
#include "db/sqlite.hpp"
#include "db/wall_time.hpp"

namespace imurig::db {

/// A stage asked for something the stored state does not allow: an unknown id, a status
/// transition that is not in status_transitions, a recording whose CRC differs from the one
/// expected, a second recording for a run. The database is unchanged when it is thrown.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StoreOptions {
  OpenOptions open;
  /// Source of wall-clock times (created_at, started_at, ...); tests fix it.
  WallClock clock;  // empty: std::chrono::system_clock::now
};

class Store {
 public:
  /// Opens (creating if needed) and migrates the database (db/migrations.hpp rules).
  explicit Store(const std::filesystem::path& path, StoreOptions options = {});

  const MigrationReport& migration() const noexcept { return migration_; }
  Database& database() noexcept { return db_; }

  // ---- stages (one transaction each) ---------------------------------------------------------

  /// The campaign and all its runs (pending, campaign_run_number 1..n, attempt 1), status running.
  CreatedCampaign create_campaign(const NewCampaign& campaign, std::span<const NewRun> runs);
  void set_campaign_status(CampaignId campaign, CampaignStatus status, std::string_view reason);

  /// Appends a run (a new slot, campaign_run_number = last + 1), pending.
  RunId add_run(CampaignId campaign, const NewRun& run);
  /// A retry: a new pending attempt of the same slot (attempt + 1, same plan and seed). The
  /// previous attempt must be the slot's latest and be failed or interrupted.
  RunId add_attempt(RunId previous);

  /// pending → running; records the devices the run is made with and started_at.
  void mark_run_started(RunId run, const DeviceIdentity& devices);
  /// running → recorded, with the bytes, their size and CRC-32 (computed here). The bytes are
  /// checked against expected_crc32c (the module's file check value) when given.
  void store_recording(RunId run, const NewRecording& recording);
  /// Truth of a run with a recording; status unchanged. Returns the truth id analyses refer to.
  TruthId store_truth(RunId run, const NewTruth& truth);
  CalibrationId store_calibration(RunId run, const NewCalibration& calibration);
  /// A noise model from a (static) run; recorded → analysed.
  NoiseModelId store_noise_model(RunId run, const NewNoiseModel& model);
  /// One estimator × init mode: the analysis row, all its metrics and, when given, its estimates;
  /// recorded → analysed (other statuses unchanged, e.g. a re-analysis of a complete run).
  AnalysisId store_analysis(RunId run, const NewAnalysis& analysis);
  /// analysed → complete; ended_at set.
  void mark_run_complete(RunId run);
  /// → failed / interrupted / skipped with the reason (exit_reason); ended_at set.
  void mark_run_failed(RunId run, std::string_view reason);
  void mark_run_interrupted(RunId run, std::string_view reason);
  void mark_run_skipped(RunId run, std::string_view reason);
  EventId record_event(const NewEvent& event);

  // ---- readers ------------------------------------------------------------------------------

  std::optional<CampaignRecord> campaign(CampaignId id);
  /// The campaign whose uuid starts with `prefix` (at least 4 characters); throws StoreError
  /// when several match.
  std::optional<CampaignRecord> campaign_by_uuid_prefix(std::string_view prefix);
  /// Newest first.
  std::vector<CampaignRecord> campaigns();
  std::optional<RunRecord> run(RunId id);
  /// Every attempt of every run, by campaign_run_number then attempt.
  std::vector<RunRecord> runs_of_campaign(CampaignId campaign);
  /// For resume: the latest attempt of the first slot (by campaign_run_number) that has no
  /// complete and no skipped attempt; nullopt when every slot is done. Its status says how far
  /// it got: pending (not started), running/recorded/analysed (half-finished by a crash — never
  /// counted done; a recorded one can be analysed from its stored bytes), failed/interrupted
  /// (ended without a retry yet: the failure policy decides add_attempt or mark_run_skipped).
  std::optional<RunRecord> first_incomplete_run(CampaignId campaign);
  /// The recording with its bytes, CRC-checked (throws StoreError when the bytes no longer match
  /// the stored CRC); nullopt when the run has none.
  std::optional<RecordingRecord> load_recording(RunId run);
  /// The host's log stored with the run's recording, CRC-checked; nullopt when it has none.
  std::optional<RigLogRecord> load_rig_log(RunId run);
  /// The newest truth of the run, series decoded.
  std::optional<TruthRecord> load_truth(RunId run);
  /// Every analysis of the run, oldest first, each with its metrics.
  std::vector<AnalysisRecord> load_analyses(RunId run);
  std::optional<std::vector<est::EstimateSample>> load_estimates(AnalysisId analysis);
  std::vector<CalibrationRecord> load_calibrations(RunId run);
  std::vector<NoiseModelRecord> load_noise_models(RunId run);
  std::vector<EventRecord> events_of_campaign(CampaignId campaign);
  /// Runs whose stored (not pruned) recording has this CRC-32 and size, oldest first: the
  /// candidates for a duplicate (compare the bytes to be sure).
  std::vector<RunId> runs_with_recording(std::uint32_t crc32, std::int64_t size_bytes);

  /// Every violated store invariant, one line each (empty = consistent): status vs stored rows,
  /// recording size/CRC vs bytes, metric_count vs metrics rows, estimates count vs blob,
  /// one running attempt per slot, a complete slot has no later attempts.
  std::vector<std::string> check_invariants();

 private:
  std::string now() const;
  RunRecord require_run(RunId id, std::string_view stage);
  void change_run_status(const RunRecord& run, RunStatus to, std::string_view reason,
                         std::string_view stage);
  void write_event(CampaignId campaign, std::optional<RunId> run, std::string_view kind,
                   std::string_view reason, const nlohmann::json& details);
  std::string run_uuid(const CampaignRecord& campaign, std::int64_t campaign_run_number,
                       std::int64_t attempt);
  RunId insert_run(const CampaignRecord& campaign, std::int64_t campaign_run_number,
                   std::int64_t attempt, const NewRun& run);
  void require_transition(std::string_view entity, std::string_view from, std::string_view to,
                          std::string_view what);

  Database db_;
  StoreOptions options_;
  MigrationReport migration_;
};

/// Every crash point name the store and the migrations define, in stage order.
std::span<const std::string_view> store_crash_points();

}  // namespace imurig::db
