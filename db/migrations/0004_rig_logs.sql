-- imurig schema version 4: the host's log of each run (position read-backs of the table, motion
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
