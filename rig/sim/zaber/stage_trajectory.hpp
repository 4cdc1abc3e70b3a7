// The simulated stage's motion as piecewise constant-acceleration segments in microsteps
// (docs/turntable.md, "The simulated stage": one clock, one world). The history up to now is
// immutable, so the state at any past instant is exact; the planned future is replaced whenever a
// command changes the motion, and the last planned segment extrapolates (a `move vel` runs on
// forever).
//
// Time is in seconds of RigClock time since start (seconds_since_start()). Each segment keeps
// both end points and is evaluated from the nearer one, so adjacent segments meet exactly and a
// positioned move ends exactly on its integer target.
#pragma once

#include <optional>
#include <vector>

namespace imurig::sim::zaber {

struct MotionSegment {
  double t0 = 0.0;
  double t1 = 0.0;  // +inf: open-ended constant rate
  double p0 = 0.0;  // microsteps at t0
  double v0 = 0.0;  // microsteps/s at t0
  double p1 = 0.0;  // at t1 (unused when open-ended)
  double v1 = 0.0;
  double a = 0.0;  // microsteps/s², constant over the segment
};

struct Kinematics {
  double p = 0.0;
  double v = 0.0;
  double a = 0.0;
};

class StageTrajectory {
 public:
  explicit StageTrajectory(double initial_position = 0.0) : initial_(initial_position) {}

  Kinematics at(double t) const;
  bool moving_at(double t) const;
  // End of the last planned segment: +inf while a constant rate runs, nullopt without motion.
  std::optional<double> planned_end() const;

  // Each replans from t: the history before t stays, the plan after t is replaced.
  // Positioned move to `target`, ending at rest, under |v| <= vmax and |a| = accel (> 0).
  void move_to(double t, double target, double vmax, double accel);
  // Ramp to `velocity` at `accel`, then hold it (velocity 0: as stop()).
  void run_at(double t, double velocity, double accel);
  // Decelerate at about `accel` to rest on an integer microstep (the ramp is stretched by less
  // than a microstep's worth so the end point is exact and the motion stays continuous).
  void stop(double t, double accel);
  // Stop at once (emergency stop, stall, driver disabled).
  void halt(double t);
  // Starts over at rest at `position` (a reset that forgets history is not physical: only for
  // a stage created anew).
  void clear(double position);

  // First instant >= t_from at which the planned motion passes `position`.
  std::optional<double> first_crossing(double t_from, double position) const;

  double motion_start() const;  // 0 without motion
  double motion_end() const;    // 0 without motion, +inf while a constant rate runs
  const std::vector<MotionSegment>& segments() const { return segments_; }

 private:
  Kinematics cut(double t);
  void append(double t0, double t1, double p0, double v0, double p1, double v1, double a);

  std::vector<MotionSegment> segments_;
  double initial_;
};

}  // namespace imurig::sim::zaber
