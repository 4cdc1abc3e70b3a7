// Fuzz target for the sequence and rig configuration parsers (docs/development.md, "Test policy": a
// fuzz target for every parser). Arbitrary bytes go to parse_campaign_string and
// parse_rig_config_string. The only accepted failure is seq::ParseError, whose message must name
// the source; any other exception, a crash or a sanitizer report is a finding. When a campaign
// parses, validation must place every finding in the file, and a campaign without validation errors
// must have a finite, ordered timeline and motion plans for every run (the validator's promise to
// the engine).
//
// toml++ is Debian's shared library, built with exceptions (sequences/toml_reader.hpp refuses a
// build without them) and without coverage instrumentation, so libFuzzer steers by our code's
// coverage: the mapping from the TOML tree to the model, the checks and the timeline.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>

#include "sequences/motion_segments.hpp"
#include "sequences/rig_config.hpp"
#include "sequences/sequence_parser.hpp"
#include "sequences/sequence_validator.hpp"
#include "sequences/timeline.hpp"

namespace {

namespace seq = imurig::seq;

void require(bool condition) {
  if (!condition) std::abort();  // a finding: libFuzzer reports the input
}

void check_timeline(const seq::Campaign& c) {
  const seq::Timeline tl = seq::build_timeline(c);  // must not throw
  require(tl.runs.size() == c.runs.size());
  require(std::isfinite(tl.total_s) && tl.total_s >= 0.0);
  double previous_end = 0.0;
  for (const seq::RunTiming& rt : tl.runs) {
    require(rt.start_s >= previous_end - 1e-6);
    require(rt.phases.size() == c.runs[rt.index].phases.size());
    double t = 0.0;
    for (const seq::PhaseTiming& pt : rt.phases) {
      require(std::isfinite(pt.start_s) && std::isfinite(pt.end_s));
      require(pt.start_s >= t - 1e-9 && pt.end_s >= pt.start_s);
      t = pt.end_s;
    }
    require(rt.phases_end_s <= rt.record_s * (1.0 + 1e-12) + 1e-9);  // it fits the record
    previous_end = rt.end_s();
    const seq::MotionPlan plan = seq::to_motion_plan(c, rt.index);
    require(plan.segments.size() == rt.phases.size());
  }
}

void check_report(const seq::ValidationReport& report) {
  for (const seq::Finding& f : report.findings) {
    require(f.place.rfind("fuzz.toml", 0) == 0);
    require(!f.message.empty());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  std::optional<seq::RigConfig> rig;
  try {
    rig = seq::parse_rig_config_string(text, "fuzz.toml");
  } catch (const seq::ParseError& e) {
    require(std::strncmp(e.what(), "fuzz.toml", 9) == 0);
  }

  seq::Campaign campaign;
  try {
    campaign = seq::parse_campaign_string(text, "fuzz.toml");
  } catch (const seq::ParseError& e) {
    require(std::strncmp(e.what(), "fuzz.toml", 9) == 0);  // every message names the source
    return 0;
  }
  const seq::ValidationReport plain = seq::validate(campaign);
  check_report(plain);
  seq::ValidationOptions limited;
  limited.stage = seq::StageLimits{720.0, 1000.0};
  limited.module = seq::ModuleBudget{1'000'000'000, std::nullopt, {}};
  check_report(seq::validate(campaign, limited));
  if (rig) check_report(seq::validate(campaign, seq::offline_validation_options(*rig)));
  if (plain.ok()) check_timeline(campaign);
  return 0;
}
