-- imurig schema version 2: what the analysis pipeline derives from a recording — calibrations,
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
