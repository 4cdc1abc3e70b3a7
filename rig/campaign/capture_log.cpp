#include "rig/campaign/capture_log.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace imurig::campaign {

namespace {

using nlohmann::json;
using rig::RigClock;

std::int64_t ns(RigClock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}
std::int64_t ns(RigClock::duration d) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
}
RigClock::time_point time_at(std::int64_t v) {
  return RigClock::time_point(
      std::chrono::duration_cast<RigClock::duration>(std::chrono::nanoseconds(v)));
}
RigClock::duration span_of(std::int64_t v) {
  return std::chrono::duration_cast<RigClock::duration>(std::chrono::nanoseconds(v));
}

json motion_json(const rig::CommandedMotion& m) {
  return {{"kind", static_cast<int>(m.kind)},
          {"t_start_ns", ns(m.t_start)},
          {"start_uncertainty_ns", ns(m.start_uncertainty)},
          {"from_rest", m.from_rest},
          {"start_deg", m.start_degrees},
          {"rate_dps", m.rate_dps},
          {"accel_dps2", m.accel_dps2},
          {"distance_deg", m.distance_degrees}};
}

rig::CommandedMotion motion_from(const json& j) {
  rig::CommandedMotion m;
  m.kind = static_cast<rig::CommandedMotion::Kind>(j.at("kind").get<int>());
  m.t_start = time_at(j.at("t_start_ns").get<std::int64_t>());
  m.start_uncertainty = span_of(j.at("start_uncertainty_ns").get<std::int64_t>());
  m.from_rest = j.at("from_rest").get<bool>();
  m.start_degrees = j.at("start_deg").get<double>();
  m.rate_dps = j.at("rate_dps").get<double>();
  m.accel_dps2 = j.at("accel_dps2").get<double>();
  m.distance_degrees = j.at("distance_deg").get<double>();
  return m;
}

}  // namespace

std::vector<std::uint8_t> encode_rig_log(const RunCapture& c) {
  json readbacks{{"microsteps", json::array()},
                 {"t_delta_ns", json::array()},
                 {"uncertainty_ns", json::array()},
                 {"busy", json::array()}};
  std::int64_t previous_t = 0;
  std::int64_t previous_steps = 0;
  for (const rig::PositionReading& r : c.readbacks) {
    readbacks["microsteps"].push_back(r.microsteps - previous_steps);
    readbacks["t_delta_ns"].push_back(ns(r.t_host) - previous_t);
    readbacks["uncertainty_ns"].push_back(ns(r.uncertainty));
    readbacks["busy"].push_back(r.busy ? 1 : 0);
    previous_t = ns(r.t_host);
    previous_steps = r.microsteps;
  }
  json sync = json::array();
  for (const auto& e : c.sync) {
    sync.push_back({e.host_send_ns, e.host_receive_ns, e.module_rx_us, e.module_tx_us});
  }
  json phases = json::array();
  for (const PhaseRecord& p : c.phases) {
    phases.push_back({{"index", p.index},
                      {"segment",
                       {{"kind", static_cast<int>(p.segment.kind)},
                        {"rate_rad_s", p.segment.rate_rad_s},
                        {"revolutions", p.segment.revolutions},
                        {"duration_s", p.segment.duration_s}}},
                      {"t_begin_ns", ns(p.t_begin)},
                      {"t_end_ns", ns(p.t_end)},
                      {"motion", motion_json(p.motion)},
                      {"stop", motion_json(p.stop)}});
  }
  json doc{{"format", kRigLogFormat},
           {"degrees_per_microstep", c.degrees_per_microstep},
           {"accel_dps2", c.accel_dps2},
           {"recording_name", c.recording_name},
           {"t_record_start_ns", ns(c.t_record_start)},
           {"downloaded", c.downloaded},
           {"readbacks", readbacks},
           {"sync", sync},
           {"phases", phases}};
  if (c.fault) {
    doc["fault"] = {{"stage", static_cast<int>(c.fault->stage)},
                    {"kind", static_cast<int>(c.fault->kind)},
                    {"message", c.fault->message}};
  }
  return json::to_cbor(doc);
}

RunCapture decode_rig_log(std::span<const std::uint8_t> bytes) {
  json doc;
  try {
    doc = json::from_cbor(bytes.begin(), bytes.end());
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("rig log: not CBOR: ") + e.what());
  }
  try {
    if (doc.at("format").get<std::string>() != kRigLogFormat) {
      throw std::invalid_argument("rig log: format '" + doc.at("format").get<std::string>() +
                                  "', this program reads " + std::string(kRigLogFormat));
    }
    RunCapture c;
    c.degrees_per_microstep = doc.at("degrees_per_microstep").get<double>();
    c.accel_dps2 = doc.at("accel_dps2").get<double>();
    c.recording_name = doc.at("recording_name").get<std::string>();
    c.t_record_start = time_at(doc.at("t_record_start_ns").get<std::int64_t>());
    c.downloaded = doc.at("downloaded").get<bool>();
    const json& rb = doc.at("readbacks");
    const std::size_t n = rb.at("microsteps").size();
    if (rb.at("t_delta_ns").size() != n || rb.at("uncertainty_ns").size() != n ||
        rb.at("busy").size() != n) {
      throw std::invalid_argument("rig log: readbacks: columns of different lengths");
    }
    std::int64_t t = 0, steps = 0;
    for (std::size_t i = 0; i < n; ++i) {
      rig::PositionReading r;
      steps += rb["microsteps"][i].get<std::int64_t>();
      t += rb["t_delta_ns"][i].get<std::int64_t>();
      r.microsteps = steps;
      r.degrees = static_cast<double>(steps) * c.degrees_per_microstep;
      r.t_host = time_at(t);
      r.uncertainty = span_of(rb["uncertainty_ns"][i].get<std::int64_t>());
      r.busy = rb["busy"][i].get<int>() != 0;
      c.readbacks.push_back(r);
    }
    for (const json& e : doc.at("sync")) {
      c.sync.push_back({e.at(0).get<std::int64_t>(), e.at(1).get<std::int64_t>(),
                        e.at(2).get<std::uint64_t>(), e.at(3).get<std::uint64_t>()});
    }
    c.clock = rig::module::fit_clock(c.sync, kClockFitKeepFraction);
    for (const json& p : doc.at("phases")) {
      PhaseRecord r;
      r.index = p.at("index").get<std::size_t>();
      const json& s = p.at("segment");
      r.segment.kind = static_cast<seq::MotionSegment::Kind>(s.at("kind").get<int>());
      r.segment.rate_rad_s = s.at("rate_rad_s").get<double>();
      r.segment.revolutions = s.at("revolutions").get<double>();
      r.segment.duration_s = s.at("duration_s").get<double>();
      r.t_begin = time_at(p.at("t_begin_ns").get<std::int64_t>());
      r.t_end = time_at(p.at("t_end_ns").get<std::int64_t>());
      r.motion = motion_from(p.at("motion"));
      r.stop = motion_from(p.at("stop"));
      c.phases.push_back(r);
    }
    if (doc.contains("fault")) {
      const json& f = doc["fault"];
      c.fault = RunFault{static_cast<RunFault::Stage>(f.at("stage").get<int>()),
                         static_cast<RunFault::Kind>(f.at("kind").get<int>()),
                         f.at("message").get<std::string>()};
    }
    return c;
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("rig log: ") + e.what());
  }
}

}  // namespace imurig::campaign
