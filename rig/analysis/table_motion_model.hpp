// The table's angle as the commanded profile predicts it, with the timing of each move fitted to
// the position read-backs (docs/campaign.md, "Truth on the rig"): between read-backs the truth is
// this profile, not a straight line, because a read-back every 20 ms at 270 °/s is 5.4° apart.
//
// A move starts from rest and follows the stage's trapezoid: ramp at the acceleration in effect,
// cruise at the commanded rate, ramp down; a relative move ramps down so that it ends exactly
// `distance` from its start (a triangle when too short to reach the rate), a velocity move ramps
// down from its stop command. Times are module seconds (the clock the samples carry); angles are
// degrees and rates °/s, as the stage reports them.
#pragma once

#include <limits>
#include <vector>

namespace imurig::analysis {

struct TableKinematics {
  double angle_deg = 0.0;
  double rate_dps = 0.0;
  double accel_dps2 = 0.0;
};

struct TableMove {
  enum class Kind { kRelative, kVelocity };
  Kind kind = Kind::kRelative;
  double t0_s = 0.0;                                          // leaves rest
  double accel_dps2 = 0.0;                                    // > 0
  double rate_dps = 0.0;                                      // signed cruise rate
  double start_deg = 0.0;                                     // angle at rest before the move
  double distance_deg = 0.0;                                  // kRelative: signed distance
  double t_stop_s = std::numeric_limits<double>::infinity();  // kVelocity: ramp down from here
  /// Kinematics at module time t (at rest before t0 and after the end).
  TableKinematics at(double t_s) const;
  /// Module time at which the move is back at rest.
  double end_s() const;
};

/// A whole run: the angle at rest before the first move, then the moves in time order (each ends
/// before the next starts, as the recorder waits for idle between phases).
class TableMotionModel {
 public:
  TableMotionModel() = default;
  TableMotionModel(double initial_deg, std::vector<TableMove> moves);
  TableKinematics at(double t_s) const;
  const std::vector<TableMove>& moves() const { return moves_; }
  std::vector<TableMove>& moves() { return moves_; }
  double initial_deg() const { return initial_deg_; }
  bool moving_near(double t_s, double margin_s) const;  // within margin of any move

 private:
  double initial_deg_ = 0.0;
  std::vector<TableMove> moves_;
};

}  // namespace imurig::analysis
