-- imurig schema version 1: campaigns, their runs and events, the raw recordings and the truth.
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
