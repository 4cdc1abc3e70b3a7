-- imurig schema version 5: the headline metrics of each analysis in one row — the paper's Table 5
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
