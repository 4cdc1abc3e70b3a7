-- imurig schema version 3: the query layer — indexes for the common questions (runs by rate,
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
