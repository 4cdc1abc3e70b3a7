// GENERATED from db/migrations/*.sql by the command in db/README.md ("Migrations"); do not
// edit by hand. tests/db/test_migrations.cpp fails when this file and the .sql files differ.
#include "db/migrations.hpp"

#include <array>

namespace imurig::db {
namespace {

// clang-format off
constexpr std::string_view kV1 = R"sql(-- imurig schema version 1: campaigns, their runs and events, the raw recordings and the truth.
-- Applied by db/migrations.cpp inside one transaction that also sets PRAGMA user_version = 1.
-- Tables are STRICT (SQLite >= 3.37): a column holds only its declared type.

PRAGMA application_id = 1229804103; -- 0x494D5247, 'IMRG': marks the file as an imurig database

-- Allowed status changes of runs and campaigns; the triggers below and the store both consult it,
-- so the rules are data in one place.
CREATE TABLE status_transitions (
  entity TEXT NOT NULL CHECK (entity IN ('run', 'campaign')),
  from_status TEXT NOT NULL,
  to_status TEXT NOT NULL,
  PRIMARY KEY (entity, from_status, to_status)
) STRICT, WITHOUT ROWID;

INSERT INTO status_transitions (entity, from_status, to_status) VALUES
  ('run', 'pending', 'running'),
  ('run', 'pending', 'failed'),
  ('run', 'pending', 'skipped'),
  ('run', 'running', 'recorded'),
  ('run', 'running', 'failed'),
  ('run', 'running', 'interrupted'),
  ('run', 'recorded', 'analysed'),
  ('run', 'recorded', 'failed'),
  ('run', 'recorded', 'interrupted'),
  ('run', 'analysed', 'complete'),
  ('run', 'analysed', 'failed'),
  ('run', 'analysed', 'interrupted'),
  ('run', 'failed', 'skipped'),
  ('run', 'interrupted', 'skipped'),
  ('campaign', 'running', 'paused'),
  ('campaign', 'running', 'complete'),
  ('campaign', 'running', 'stopped'),
  ('campaign', 'running', 'aborted'),
  ('campaign', 'running', 'failed'),
  ('campaign', 'paused', 'running'),
  ('campaign', 'paused', 'stopped'),
  ('campaign', 'paused', 'aborted'),
  ('campaign', 'stopped', 'running'),
  ('campaign', 'aborted', 'running'),
  ('campaign', 'failed', 'running');

CREATE TABLE campaigns (
  id INTEGER PRIMARY KEY,
  uuid TEXT NOT NULL UNIQUE CHECK (length(uuid) = 36),
  name TEXT NOT NULL,
  operator TEXT NOT NULL DEFAULT '',
  notes TEXT NOT NULL DEFAULT '',
  rig_kind TEXT NOT NULL CHECK (rig_kind IN ('hardware', 'simulation', 'import')),
  sequence_path TEXT NOT NULL DEFAULT '',
  sequence_text TEXT NOT NULL,
  sequence_sha256 TEXT NOT NULL CHECK (length(sequence_sha256) = 64),
  failure_policy TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(failure_policy)),
  rig_config TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(rig_config)),
  seed INTEGER,
  program_version TEXT NOT NULL,
  status TEXT NOT NULL DEFAULT 'running'
    CHECK (status IN ('running', 'paused', 'complete', 'stopped', 'aborted', 'failed')),
  status_reason TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL,
  ended_at TEXT
) STRICT;

-- One row per attempt of one run of a campaign: a retry is a new row with attempt + 1, so every
-- attempt keeps its own devices, times, recording and exit reason.
CREATE TABLE runs (
  id INTEGER PRIMARY KEY,
  uuid TEXT NOT NULL UNIQUE CHECK (length(uuid) = 36),
  run_number INTEGER NOT NULL UNIQUE CHECK (run_number >= 1),
  campaign_id INTEGER NOT NULL REFERENCES campaigns (id),
  campaign_run_number INTEGER NOT NULL CHECK (campaign_run_number >= 1),
  attempt INTEGER NOT NULL DEFAULT 1 CHECK (attempt >= 1),
  name TEXT NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('rotation', 'static')),
  rate_dps REAL NOT NULL DEFAULT 0,
  revolutions REAL,
  record_s REAL NOT NULL DEFAULT 0,
  plan TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(plan)),
  seed INTEGER,
  status TEXT NOT NULL DEFAULT 'pending'
    CHECK (status IN ('pending', 'running', 'recorded', 'analysed', 'complete', 'interrupted',
                      'failed', 'skipped')),
  exit_reason TEXT NOT NULL DEFAULT '',
  turntable_id TEXT,
  turntable_firmware TEXT,
  module_serial TEXT,
  module_firmware TEXT,
  sensor_firmware TEXT,
  devices TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(devices)),
  created_at TEXT NOT NULL,
  started_at TEXT,
  ended_at TEXT,
  UNIQUE (campaign_id, campaign_run_number, attempt)
) STRICT;

-- Everything that happened to a campaign or run, in order: status changes (written by the store
-- with every transition), interruptions (kind interrupt, emergency_stop, stop, abort, estop),
-- faults, retries. run_id is NULL for campaign-level events.
CREATE TABLE run_events (
  id INTEGER PRIMARY KEY,
  campaign_id INTEGER NOT NULL REFERENCES campaigns (id),
  run_id INTEGER REFERENCES runs (id),
  wall_time TEXT NOT NULL,
  rig_time_ns INTEGER,
  kind TEXT NOT NULL CHECK (kind <> ''),
  reason TEXT NOT NULL DEFAULT '',
  details TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(details))
) STRICT;

-- The exact bytes downloaded from the module, one file per run attempt. The BLOB is the last
-- column so that reading the metadata never pages in the megabytes behind it. bytes is NULL only
-- when the file was pruned later to save space (pruned_at set; size and CRC kept).
CREATE TABLE recordings (
  run_id INTEGER PRIMARY KEY REFERENCES runs (id),
  format_version INTEGER NOT NULL,
  source TEXT NOT NULL CHECK (source IN ('download', 'simulation', 'import')),
  file_name TEXT NOT NULL DEFAULT '',
  size_bytes INTEGER NOT NULL CHECK (size_bytes >= 0),
  crc32 INTEGER NOT NULL CHECK (crc32 BETWEEN 0 AND 4294967295),
  decode_summary TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(decode_summary)),
  stored_at TEXT NOT NULL,
  pruned_at TEXT,
  bytes BLOB,
  CHECK ((bytes IS NULL) = (pruned_at IS NOT NULL)),
  CHECK (bytes IS NULL OR length(bytes) = size_bytes)
) STRICT;

-- The reconstructed (or, in simulation, exact) attitude truth of a run; series is the blob of
-- db/series_codec.hpp ("IMTS"). A run may get a newer truth later; analyses name the one used.
CREATE TABLE truth (
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs (id),
  method TEXT NOT NULL CHECK (method <> ''),
  flags TEXT NOT NULL DEFAULT '[]' CHECK (json_valid(flags) AND json_type(flags) = 'array'),
  sample_count INTEGER NOT NULL CHECK (sample_count >= 0),
  t_first_ns INTEGER,
  t_last_ns INTEGER,
  max_rate_dps REAL NOT NULL DEFAULT 0,
  motion_samples INTEGER NOT NULL DEFAULT 0,
  has_gyro_bias INTEGER NOT NULL DEFAULT 0 CHECK (has_gyro_bias IN (0, 1)),
  max_deviation_deg REAL,
  summary TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(summary)),
  program_version TEXT NOT NULL,
  stored_at TEXT NOT NULL,
  series BLOB NOT NULL
) STRICT;

-- Invariants the database keeps by itself, whoever writes to it.

CREATE TRIGGER runs_insert_pending BEFORE INSERT ON runs
WHEN NEW.status <> 'pending'
BEGIN
  SELECT RAISE(ABORT, 'a new run must start pending');
END;

CREATE TRIGGER runs_status_transition BEFORE UPDATE OF status ON runs
WHEN NEW.status IS NOT OLD.status AND NOT EXISTS (
  SELECT 1 FROM status_transitions
  WHERE entity = 'run' AND from_status = OLD.status AND to_status = NEW.status)
BEGIN
  SELECT RAISE(ABORT, 'run status transition not allowed');
END;

CREATE TRIGGER runs_status_needs_recording BEFORE UPDATE OF status ON runs
WHEN NEW.status IN ('recorded', 'analysed', 'complete')
  AND NOT EXISTS (SELECT 1 FROM recordings WHERE run_id = NEW.id)
BEGIN
  SELECT RAISE(ABORT, 'run status recorded/analysed/complete needs a stored recording');
END;

CREATE TRIGGER campaigns_status_transition BEFORE UPDATE OF status ON campaigns
WHEN NEW.status IS NOT OLD.status AND NOT EXISTS (
  SELECT 1 FROM status_transitions
  WHERE entity = 'campaign' AND from_status = OLD.status AND to_status = NEW.status)
BEGIN
  SELECT RAISE(ABORT, 'campaign status transition not allowed');
END;

CREATE TRIGGER run_events_same_campaign BEFORE INSERT ON run_events
WHEN NEW.run_id IS NOT NULL
  AND (SELECT campaign_id FROM runs WHERE id = NEW.run_id) IS NOT NEW.campaign_id
BEGIN
  SELECT RAISE(ABORT, 'event run_id belongs to another campaign');
END;

CREATE TRIGGER recordings_keep_while_recorded BEFORE DELETE ON recordings
WHEN (SELECT status FROM runs WHERE id = OLD.run_id) IN ('recorded', 'analysed', 'complete')
BEGIN
  SELECT RAISE(ABORT, 'recording of a recorded/analysed/complete run cannot be deleted');
END;

CREATE TRIGGER recordings_immutable BEFORE UPDATE ON recordings
WHEN NEW.bytes IS NOT NULL OR NEW.size_bytes IS NOT OLD.size_bytes OR NEW.crc32 IS NOT OLD.crc32
  OR NEW.run_id IS NOT OLD.run_id
BEGIN
  SELECT RAISE(ABORT, 'a stored recording is immutable (only pruning its bytes is allowed)');
END;

CREATE TRIGGER truth_needs_recording BEFORE INSERT ON truth
WHEN NOT EXISTS (SELECT 1 FROM recordings WHERE run_id = NEW.run_id)
BEGIN
  SELECT RAISE(ABORT, 'truth needs the run''s recording');
END;
)sql";

constexpr std::string_view kV2 = R"sql(-- imurig schema version 2: what the analysis pipeline derives from a recording — calibrations,
-- noise models (Allan analysis of static runs), estimator analyses, their metrics (long format:
-- a new metric is a new name, not a migration) and optional per-sample estimates.

-- Kinds of calibration; a new kind is one INSERT in a later migration, not a table rebuild.
CREATE TABLE calibration_kinds (
  kind TEXT PRIMARY KEY,
  description TEXT NOT NULL
) STRICT, WITHOUT ROWID;

INSERT INTO calibration_kinds (kind, description) VALUES
  ('gyro_bias', 'gyroscope bias from the rest phase, rad/s per axis'),
  ('acc_bias', 'accelerometer bias, m/s^2 per axis'),
  ('acc_scale', 'accelerometer scale and misalignment matrix'),
  ('mag_hard_iron', 'magnetometer hard-iron offset (circle or ellipsoid centre), uT'),
  ('mag_soft_iron', 'magnetometer soft-iron matrix'),
  ('mounting', 'sensor mounting rotation on the table (from the rest phase)'),
  ('heading_offset', 'heading of the table zero in the world frame'),
  ('clock', 'module clock offset and rate ratio against the host clock');

CREATE TABLE calibrations (
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs (id),
  kind TEXT NOT NULL REFERENCES calibration_kinds (kind),
  method TEXT NOT NULL DEFAULT '',
  value TEXT NOT NULL CHECK (json_valid(value)),
  quality TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(quality)),
  status TEXT NOT NULL CHECK (status IN ('ok', 'warning', 'rejected')),
  program_version TEXT NOT NULL,
  created_at TEXT NOT NULL
) STRICT;

-- Sensor noise model of one sensor from a (static) run: every Allan term per axis, with units,
-- in `model` (JSON). Kalibr-style exports read from here.
CREATE TABLE noise_models (
  id INTEGER PRIMARY KEY,
  source_run_id INTEGER NOT NULL REFERENCES runs (id),
  sensor TEXT NOT NULL CHECK (sensor IN ('gyr', 'acc', 'mag')),
  method TEXT NOT NULL DEFAULT '',
  model TEXT NOT NULL CHECK (json_valid(model)),
  program_version TEXT NOT NULL,
  created_at TEXT NOT NULL
) STRICT;

-- One estimator in one initialisation mode on one run, with everything needed to reproduce it.
-- A re-analysis adds a row; the views use the newest per (run, estimator, init_mode).
-- metric_count is the number of metrics rows written with it (checked by the store's
-- invariant check: an analysis is never half-stored).
CREATE TABLE analyses (
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs (id),
  truth_id INTEGER REFERENCES truth (id),
  estimator TEXT NOT NULL CHECK (estimator <> ''),
  init_mode TEXT NOT NULL CHECK (init_mode <> ''),
  params TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(params)),
  params_fingerprint TEXT NOT NULL,
  options TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(options)),
  diagnostics TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(diagnostics)),
  program_version TEXT NOT NULL,
  metric_count INTEGER NOT NULL CHECK (metric_count >= 0),
  created_at TEXT NOT NULL
) STRICT;

-- value NULL = NaN (SQLite has no NaN): the metric's window had no samples.
CREATE TABLE metrics (
  analysis_id INTEGER NOT NULL REFERENCES analyses (id) ON DELETE CASCADE,
  name TEXT NOT NULL CHECK (name <> ''),
  value REAL,
  unit TEXT NOT NULL,
  PRIMARY KEY (analysis_id, name)
) STRICT, WITHOUT ROWID;

-- Optional per-sample output of an analysis ("IMES" blob of db/series_codec.hpp).
CREATE TABLE estimates (
  analysis_id INTEGER PRIMARY KEY REFERENCES analyses (id) ON DELETE CASCADE,
  sample_count INTEGER NOT NULL CHECK (sample_count >= 0),
  series BLOB NOT NULL
) STRICT;

CREATE TRIGGER calibrations_need_recording BEFORE INSERT ON calibrations
WHEN NOT EXISTS (SELECT 1 FROM recordings WHERE run_id = NEW.run_id)
BEGIN
  SELECT RAISE(ABORT, 'calibration needs the run''s recording');
END;

CREATE TRIGGER noise_models_need_recording BEFORE INSERT ON noise_models
WHEN NOT EXISTS (SELECT 1 FROM recordings WHERE run_id = NEW.source_run_id)
BEGIN
  SELECT RAISE(ABORT, 'noise model needs the run''s recording');
END;

CREATE TRIGGER analyses_need_recording BEFORE INSERT ON analyses
WHEN NOT EXISTS (SELECT 1 FROM recordings WHERE run_id = NEW.run_id)
BEGIN
  SELECT RAISE(ABORT, 'analysis needs the run''s recording');
END;

CREATE TRIGGER analyses_truth_of_same_run BEFORE INSERT ON analyses
WHEN NEW.truth_id IS NOT NULL
  AND (SELECT run_id FROM truth WHERE id = NEW.truth_id) IS NOT NEW.run_id
BEGIN
  SELECT RAISE(ABORT, 'analysis truth_id belongs to another run');
END;

-- Status 'analysed' (and so 'complete') now also needs a stored result.
CREATE TRIGGER runs_analysed_needs_result BEFORE UPDATE OF status ON runs
WHEN NEW.status IN ('analysed', 'complete')
  AND NOT EXISTS (SELECT 1 FROM analyses WHERE run_id = NEW.id)
  AND NOT EXISTS (SELECT 1 FROM noise_models WHERE source_run_id = NEW.id)
BEGIN
  SELECT RAISE(ABORT, 'run status analysed/complete needs a stored analysis or noise model');
END;
)sql";

constexpr std::string_view kV3 = R"sql(-- imurig schema version 3: the query layer — indexes for the common questions (runs by rate,
-- campaign, module, firmware, status, time; analyses by estimator; metrics by name and value)
-- and documented views, so plain sqlite3 answers them without knowing the table layout.

CREATE INDEX runs_by_rate ON runs (rate_dps);
CREATE INDEX runs_by_module ON runs (module_serial, module_firmware);
CREATE INDEX runs_by_status ON runs (status, campaign_id);
CREATE INDEX runs_by_started ON runs (started_at);
CREATE INDEX campaigns_by_created ON campaigns (created_at);
CREATE INDEX campaigns_by_name ON campaigns (name);
CREATE INDEX campaigns_by_sequence ON campaigns (sequence_sha256);
CREATE INDEX run_events_by_run ON run_events (run_id, id);
CREATE INDEX run_events_by_campaign ON run_events (campaign_id, id);
CREATE INDEX truth_by_run ON truth (run_id, id);
CREATE INDEX calibrations_by_run ON calibrations (run_id, kind, id);
CREATE INDEX noise_models_by_run ON noise_models (source_run_id, sensor, id);
CREATE INDEX analyses_by_run ON analyses (run_id, estimator, init_mode, id);
CREATE INDEX analyses_by_estimator ON analyses (estimator, init_mode);
CREATE INDEX analyses_by_truth ON analyses (truth_id);
CREATE INDEX metrics_by_name ON metrics (name, value);

-- Fixed planner statistics (SQLite's "fixed results of ANALYZE", sqlite.org/lang_analyze.html):
-- the shape of a typical lab database (10,000 run attempts in 100 campaigns, ~6 rates, ~10
-- modules, 8 estimators x 2 init modes, ~40 metrics per analysis), so that from the first run
-- on, a query filtered by rate and estimator starts from the runs of that rate instead of
-- walking every metric of that name. Each stat is "rows avg-rows-per-key-prefix...". A real
-- ANALYZE on a grown database replaces them with measured ones.
ANALYZE sqlite_schema;
DELETE FROM sqlite_stat1;
INSERT INTO sqlite_stat1 (tbl, idx, stat) VALUES
  ('campaigns', 'sqlite_autoindex_campaigns_1', '100 1'),
  ('campaigns', 'campaigns_by_created', '100 1'),
  ('campaigns', 'campaigns_by_name', '100 3'),
  ('campaigns', 'campaigns_by_sequence', '100 5'),
  ('runs', 'sqlite_autoindex_runs_1', '10000 1'),
  ('runs', 'sqlite_autoindex_runs_2', '10000 1'),
  ('runs', 'sqlite_autoindex_runs_3', '10000 100 2 1'),
  ('runs', 'runs_by_rate', '10000 1500'),
  ('runs', 'runs_by_module', '10000 1000 300'),
  ('runs', 'runs_by_status', '10000 2500 25'),
  ('runs', 'runs_by_started', '10000 1'),
  ('run_events', 'run_events_by_run', '60000 6 1'),
  ('run_events', 'run_events_by_campaign', '60000 600 1'),
  ('truth', 'truth_by_run', '10000 1 1'),
  ('calibrations', 'calibrations_by_run', '30000 3 1 1'),
  ('noise_models', 'noise_models_by_run', '300 3 1 1'),
  ('analyses', 'analyses_by_run', '160000 16 2 1 1'),
  ('analyses', 'analyses_by_estimator', '160000 20000 10000'),
  ('analyses', 'analyses_by_truth', '160000 16'),
  ('metrics', 'metrics', '6400000 40 1'),
  ('metrics', 'metrics_by_name', '6400000 160000 2');
ANALYZE sqlite_schema;

-- v_latest_analyses: the newest analysis of each (run, estimator, init_mode); a re-analysis
-- replaces the old one here while both stay in `analyses`.
CREATE VIEW v_latest_analyses AS
SELECT a.*
FROM analyses AS a
WHERE a.id = (
  SELECT max(b.id) FROM analyses AS b
  WHERE b.run_id = a.run_id AND b.estimator = a.estimator AND b.init_mode = a.init_mode);

-- v_run_summary: one row per run attempt with its campaign, devices, times and what is stored.
CREATE VIEW v_run_summary AS
SELECT
  r.id AS run_id,
  r.uuid AS run_uuid,
  r.run_number,
  c.id AS campaign_id,
  c.uuid AS campaign_uuid,
  c.name AS campaign,
  c.rig_kind,
  r.campaign_run_number,
  r.attempt,
  r.name AS run_name,
  r.kind,
  r.rate_dps,
  r.revolutions,
  r.record_s,
  r.status,
  r.exit_reason,
  r.turntable_id,
  r.turntable_firmware,
  r.module_serial,
  r.module_firmware,
  r.sensor_firmware,
  r.seed,
  r.created_at,
  r.started_at,
  r.ended_at,
  round((julianday(r.ended_at) - julianday(r.started_at)) * 86400.0, 3) AS duration_s,
  rec.size_bytes AS recording_bytes,
  CASE WHEN rec.run_id IS NULL THEN NULL ELSE printf('%08x', rec.crc32) END AS recording_crc32,
  CASE WHEN rec.run_id IS NULL THEN NULL ELSE rec.pruned_at IS NOT NULL END AS recording_pruned,
  (SELECT count(*) FROM truth AS t WHERE t.run_id = r.id) AS truth_count,
  (SELECT count(*) FROM analyses AS a WHERE a.run_id = r.id) AS analysis_count
FROM runs AS r
JOIN campaigns AS c ON c.id = r.campaign_id
LEFT JOIN recordings AS rec ON rec.run_id = r.id;

-- v_metrics_by_run_estimator: every metric of the newest analysis per (run, estimator, init),
-- long format, with the run's identifying columns for filtering.
CREATE VIEW v_metrics_by_run_estimator AS
SELECT
  r.id AS run_id,
  r.run_number,
  r.campaign_id,
  c.name AS campaign,
  r.campaign_run_number,
  r.attempt,
  r.name AS run_name,
  r.rate_dps,
  r.status AS run_status,
  r.module_serial,
  r.module_firmware,
  r.started_at,
  a.id AS analysis_id,
  a.estimator,
  a.init_mode,
  a.params_fingerprint,
  a.program_version,
  m.name AS metric,
  m.value,
  m.unit
FROM v_latest_analyses AS a
JOIN runs AS r ON r.id = a.run_id
JOIN campaigns AS c ON c.id = r.campaign_id
JOIN metrics AS m ON m.analysis_id = a.id;

-- v_table5: the paper's Table 5 layout — completed runs × estimators × init modes, RMSE of each
-- quaternion component (unitless; the paper prints them scaled, apparently x100) and of each
-- gyro-bias component (rad/s; NULL without a known true bias), plus our headline errors (deg).
CREATE VIEW v_table5 AS
SELECT
  r.id AS run_id,
  r.run_number,
  r.campaign_id,
  c.name AS campaign,
  r.campaign_run_number,
  r.name AS run_name,
  r.rate_dps,
  a.estimator,
  a.init_mode,
  a.id AS analysis_id,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'q_rmse_w') AS q_rmse_w,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'q_rmse_x') AS q_rmse_x,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'q_rmse_y') AS q_rmse_y,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'q_rmse_z') AS q_rmse_z,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'gyro_bias_rmse_x')
    AS gyro_bias_rmse_x,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'gyro_bias_rmse_y')
    AS gyro_bias_rmse_y,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'gyro_bias_rmse_z')
    AS gyro_bias_rmse_z,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'total_error_rmse_deg')
    AS total_error_rmse_deg,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'total_error_late_rmse_deg')
    AS total_error_late_rmse_deg,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'heading_error_rmse_deg')
    AS heading_error_rmse_deg,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'inclination_error_rmse_deg')
    AS inclination_error_rmse_deg
FROM v_latest_analyses AS a
JOIN runs AS r ON r.id = a.run_id
JOIN campaigns AS c ON c.id = r.campaign_id
WHERE r.status = 'complete';

-- v_failed_runs: attempts that did not complete — failed, interrupted or skipped — with why.
CREATE VIEW v_failed_runs AS
SELECT
  r.id AS run_id,
  r.run_number,
  r.campaign_id,
  c.name AS campaign,
  r.campaign_run_number,
  r.attempt,
  r.name AS run_name,
  r.rate_dps,
  r.status,
  r.exit_reason,
  r.module_serial,
  r.turntable_id,
  r.started_at,
  r.ended_at,
  (SELECT count(*) FROM run_events AS e WHERE e.run_id = r.id AND e.kind <> 'status')
    AS event_count
FROM runs AS r
JOIN campaigns AS c ON c.id = r.campaign_id
WHERE r.status IN ('failed', 'interrupted', 'skipped');

-- v_campaign_summary: progress of each campaign — slots (runs of the sequence), slots done
-- (an attempt complete) or given up (skipped), attempts started, failures and interruptions.
CREATE VIEW v_campaign_summary AS
SELECT
  c.id AS campaign_id,
  c.uuid AS campaign_uuid,
  c.name AS campaign,
  c.rig_kind,
  c.operator,
  c.status,
  c.status_reason,
  c.sequence_sha256,
  c.program_version,
  c.created_at,
  c.ended_at,
  (SELECT count(DISTINCT campaign_run_number) FROM runs WHERE campaign_id = c.id) AS runs,
  (SELECT count(DISTINCT campaign_run_number) FROM runs
    WHERE campaign_id = c.id AND status = 'complete') AS runs_complete,
  (SELECT count(DISTINCT campaign_run_number) FROM runs
    WHERE campaign_id = c.id AND status = 'skipped') AS runs_skipped,
  (SELECT count(*) FROM runs WHERE campaign_id = c.id AND started_at IS NOT NULL) AS attempts,
  (SELECT count(*) FROM runs WHERE campaign_id = c.id AND status = 'failed') AS attempts_failed,
  (SELECT count(*) FROM runs WHERE campaign_id = c.id AND status = 'interrupted')
    AS attempts_interrupted
FROM campaigns AS c;

-- v_events: the event log with campaign and run names, oldest first within a campaign.
CREATE VIEW v_events AS
SELECT
  e.id AS event_id,
  e.campaign_id,
  c.name AS campaign,
  e.run_id,
  r.run_number,
  r.campaign_run_number,
  r.attempt,
  e.wall_time,
  e.rig_time_ns,
  e.kind,
  e.reason,
  e.details
FROM run_events AS e
JOIN campaigns AS c ON c.id = e.campaign_id
LEFT JOIN runs AS r ON r.id = e.run_id;

-- v_noise_models: noise models with the run and module they come from.
CREATE VIEW v_noise_models AS
SELECT
  n.id AS noise_model_id,
  n.sensor,
  n.method,
  n.model,
  n.program_version,
  n.created_at,
  r.id AS run_id,
  r.run_number,
  r.name AS run_name,
  r.module_serial,
  r.module_firmware,
  r.sensor_firmware
FROM noise_models AS n
JOIN runs AS r ON r.id = n.source_run_id;
)sql";

constexpr std::string_view kV4 = R"sql(-- imurig schema version 4: the host's log of each run (position read-backs of the table, motion
-- commands, time-sync exchanges; format in rig/campaign/capture_log.hpp). It is raw data like the
-- recording and is stored in the same transaction as the recording, so the truth can always be
-- reconstructed again, and a run killed after its recording was stored resumes at the truth stage.

CREATE TABLE rig_logs (
  run_id INTEGER PRIMARY KEY REFERENCES recordings (run_id),
  format TEXT NOT NULL CHECK (format <> ''),
  size_bytes INTEGER NOT NULL CHECK (size_bytes >= 0),
  crc32 INTEGER NOT NULL CHECK (crc32 BETWEEN 0 AND 4294967295),
  bytes BLOB NOT NULL,
  CHECK (length(bytes) = size_bytes)
) STRICT;
)sql";

constexpr std::string_view kV5 = R"sql(-- imurig schema version 5: the headline metrics of each analysis in one row — the paper's Table 5
-- (RMSE of each quaternion component) and our headline errors, the columns `rig query results`
-- lists. Kept by a trigger on metrics, so every writer (the store, an importer, plain sqlite3)
-- keeps it right, in the same transaction as the metric rows. The long-format `metrics` table
-- stays the record; this is its index for listings: thousands of analyses then cost one row read
-- each instead of nine primary-key lookups in a table of millions of rows.

CREATE TABLE analysis_headlines (
  analysis_id INTEGER PRIMARY KEY REFERENCES analyses (id) ON DELETE CASCADE,
  q_rmse_w REAL,
  q_rmse_x REAL,
  q_rmse_y REAL,
  q_rmse_z REAL,
  total_error_rmse_deg REAL,
  heading_error_motion_rmse_deg REAL,
  inclination_error_motion_rmse_deg REAL,
  total_error_late_rmse_deg REAL,
  settling_time_s REAL
) STRICT;

INSERT INTO analysis_headlines
SELECT
  a.id,
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'q_rmse_w'),
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'q_rmse_x'),
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'q_rmse_y'),
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'q_rmse_z'),
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'total_error_rmse_deg'),
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'heading_error_motion_rmse_deg'),
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'inclination_error_motion_rmse_deg'),
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'total_error_late_rmse_deg'),
  (SELECT value FROM metrics WHERE analysis_id = a.id AND name = 'settling_time_s')
FROM analyses AS a;

-- Metrics are written once and never updated (a re-analysis is a new analysis), so an insert
-- trigger is the whole rule; deleting an analysis cascades to its row here.
CREATE TRIGGER metrics_headline AFTER INSERT ON metrics
WHEN NEW.name IN ('q_rmse_w', 'q_rmse_x', 'q_rmse_y', 'q_rmse_z', 'total_error_rmse_deg',
                  'heading_error_motion_rmse_deg', 'inclination_error_motion_rmse_deg',
                  'total_error_late_rmse_deg', 'settling_time_s')
BEGIN
  INSERT OR IGNORE INTO analysis_headlines (analysis_id) VALUES (NEW.analysis_id);
  UPDATE analysis_headlines SET
    q_rmse_w = CASE WHEN NEW.name = 'q_rmse_w' THEN NEW.value ELSE q_rmse_w END,
    q_rmse_x = CASE WHEN NEW.name = 'q_rmse_x' THEN NEW.value ELSE q_rmse_x END,
    q_rmse_y = CASE WHEN NEW.name = 'q_rmse_y' THEN NEW.value ELSE q_rmse_y END,
    q_rmse_z = CASE WHEN NEW.name = 'q_rmse_z' THEN NEW.value ELSE q_rmse_z END,
    total_error_rmse_deg =
      CASE WHEN NEW.name = 'total_error_rmse_deg' THEN NEW.value ELSE total_error_rmse_deg END,
    heading_error_motion_rmse_deg =
      CASE WHEN NEW.name = 'heading_error_motion_rmse_deg' THEN NEW.value
           ELSE heading_error_motion_rmse_deg END,
    inclination_error_motion_rmse_deg =
      CASE WHEN NEW.name = 'inclination_error_motion_rmse_deg' THEN NEW.value
           ELSE inclination_error_motion_rmse_deg END,
    total_error_late_rmse_deg =
      CASE WHEN NEW.name = 'total_error_late_rmse_deg' THEN NEW.value
           ELSE total_error_late_rmse_deg END,
    settling_time_s = CASE WHEN NEW.name = 'settling_time_s' THEN NEW.value ELSE settling_time_s END
  WHERE analysis_id = NEW.analysis_id;
END;
)sql";

constexpr std::array<Migration, 5> kMigrations = {{
    Migration{1, "0001_run_data.sql", kV1},
    Migration{2, "0002_analysis_results.sql", kV2},
    Migration{3, "0003_query_layer.sql", kV3},
    Migration{4, "0004_rig_logs.sql", kV4},
    Migration{5, "0005_analysis_headlines.sql", kV5},
}};
// clang-format on

}  // namespace

std::span<const Migration> migrations() {
  return kMigrations;
}

}  // namespace imurig::db
