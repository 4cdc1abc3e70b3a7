#include "sequences/timeline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "sequences/motion_math.hpp"

namespace imurig::seq {
namespace {

[[noreturn]] void undefined(const Run& run, std::size_t phase, const std::string& what) {
  throw std::invalid_argument(
      fmt::format("timeline: run '{}' phase {}: {}", run.name, phase + 1, what));
}

}  // namespace

RunTiming build_run_timing(const Campaign& campaign, std::size_t run_index,
                           const RecordSizes& sizes) {
  const Run& run = campaign.runs.at(run_index);
  const double accel = campaign.rig.table_accel_dps2;
  if (!std::isfinite(accel) || accel <= 0.0) {
    throw std::invalid_argument("timeline: rig.table_accel_dps2 must be finite and > 0");
  }
  if (run.record_length_s && (!std::isfinite(*run.record_length_s) || *run.record_length_s < 0.0)) {
    throw std::invalid_argument(
        fmt::format("timeline: run '{}': record_length_s must be finite and >= 0", run.name));
  }
  RunTiming rt;
  rt.index = run_index;
  rt.name = run.name;
  double t = 0.0;
  for (std::size_t i = 0; i < run.phases.size(); ++i) {
    const Phase& p = run.phases[i];
    PhaseTiming pt;
    pt.index = i;
    pt.kind = p.kind;
    pt.start_s = t;
    switch (p.kind) {
      case Phase::Kind::kRest:
      case Phase::Kind::kStatic:
        if (!std::isfinite(p.duration_s) || p.duration_s < 0.0)
          undefined(run, i, "duration must be finite and >= 0");
        t += p.duration_s;
        break;
      case Phase::Kind::kRestUntilEnd:
        t = std::max(t, run.record_length_s.value_or(t));
        break;
      case Phase::Kind::kRotateFor:
      case Phase::Kind::kRotateRevolutions: {
        if (!std::isfinite(p.rate_dps) || p.rate_dps == 0.0)
          undefined(run, i, "rate_dps must be finite and non-zero");
        if (p.kind == Phase::Kind::kRotateFor &&
            (!std::isfinite(p.duration_s) || p.duration_s <= 0.0))
          undefined(run, i, "duration must be finite and > 0");
        if (p.kind == Phase::Kind::kRotateRevolutions &&
            (!std::isfinite(p.revolutions) || p.revolutions <= 0.0))
          undefined(run, i, "revolutions must be finite and > 0");
        const RotationShape s = rotation_shape_si(p, accel);
        const double sign = p.rate_dps > 0.0 ? 1.0 : -1.0;
        pt.ramp_s = s.ramp_s;
        pt.cruise_s = s.cruise_s;
        pt.peak_rate_dps = sign * s.peak_rate * kRadToDeg;
        pt.angle_deg = p.kind == Phase::Kind::kRotateRevolutions ? sign * p.revolutions * 360.0
                                                                 : sign * s.angle * kRadToDeg;
        t += s.duration_s();
        if (!rt.has_motion) rt.motion_start_s = pt.start_s;
        rt.has_motion = true;
        rt.motion_end_s = t;
        break;
      }
    }
    if (!std::isfinite(t)) undefined(run, i, "the phase does not end in finite time");
    pt.end_s = t;
    rt.phases.push_back(pt);
  }
  rt.phases_end_s = t;
  rt.record_s = run.record_length_s.value_or(t);
  rt.samples = expected_samples(campaign.rig.sensor, rt.record_s);
  rt.bytes = recording_bytes_per_s(campaign.rig.sensor, sizes) * rt.record_s;
  return rt;
}

Timeline build_timeline(const Campaign& campaign, const RecordSizes& sizes) {
  Timeline tl;
  double t = 0.0;
  for (std::size_t i = 0; i < campaign.runs.size(); ++i) {
    RunTiming rt = build_run_timing(campaign, i, sizes);
    rt.start_s = t;
    t = rt.end_s();
    tl.samples += rt.samples;
    tl.bytes += rt.bytes;
    tl.runs.push_back(std::move(rt));
  }
  tl.total_s = t;
  return tl;
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds)) return fmt::format("{} s", seconds);
  if (seconds < 60.0) return fmt::format("{:.1f} s", seconds);
  if (seconds > 1e12) return fmt::format("{:.6g} s", seconds);
  const double rounded = std::round(seconds);
  const auto total = static_cast<long long>(rounded);
  const long long h = total / 3600;
  const long long m = (total % 3600) / 60;
  const long long s = total % 60;
  if (h > 0) return fmt::format("{} h {:02} min {:02} s", h, m, s);
  return fmt::format("{} min {:02} s", m, s);
}

}  // namespace imurig::seq
