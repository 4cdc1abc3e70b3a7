// The validator: every finding with its severity, place (file:line:col) and message.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "sequences/sequence_parser.hpp"
#include "sequences/sequence_validator.hpp"
#include "sequences/storage_estimate.hpp"
#include "sequences/toml_reader.hpp"
#include "tests/sequences/sequence_test_support.hpp"

namespace imurig::seq {
namespace {

using test::find_pos;
using test::shipped;

ValidationOptions generous() {
  ValidationOptions o;
  o.stage = StageLimits{720.0, 1000.0};
  return o;
}

std::vector<Finding> errors_of(const ValidationReport& r) {
  std::vector<Finding> out;
  std::copy_if(r.findings.begin(), r.findings.end(), std::back_inserter(out),
               [](const Finding& f) { return f.severity == Severity::kError; });
  return out;
}

bool has_message(const ValidationReport& r, Severity s, const std::string& part) {
  return std::any_of(r.findings.begin(), r.findings.end(), [&](const Finding& f) {
    return f.severity == s && f.message.find(part) != std::string::npos;
  });
}

std::string dump(const ValidationReport& r) {
  std::string out;
  for (const Finding& f : r.findings) out += to_string(f) + "\n";
  return out;
}

// A one-run campaign around `run_body` (the lines after [[runs]]).
std::string one_run(const std::string& run_body, const std::string& header = "") {
  return "name = \"v\"\n" + header + "[[runs]]\nname = \"r\"\n" + run_body;
}

TEST(SequenceValidator, RateAboveTheStagesLimit) {
  const std::string text = read_text_file(shipped("table4.toml"));
  const Campaign c = parse_campaign_string(text, "table4.toml");
  ValidationOptions o;
  o.stage = StageLimits{200.0, 1000.0};
  const ValidationReport r = validate(c, o);
  const std::vector<Finding> e = errors_of(r);
  ASSERT_EQ(e.size(), 1u) << dump(r);
  const SourcePos at = find_pos(text, "270, revolutions");
  EXPECT_EQ(e[0].where, at);
  EXPECT_EQ(e[0].place, format_place("table4.toml", at));
  EXPECT_EQ(e[0].run, 4u);
  EXPECT_EQ(e[0].phase, 1u);
  EXPECT_EQ(e[0].context, "run 'run5-270dps' phase 2");
  EXPECT_NE(e[0].message.find("rate_dps = 270 °/s exceeds the stage's maximum speed 200 °/s"),
            std::string::npos)
      << e[0].message;
  EXPECT_EQ(to_string(e[0]).rfind("table4.toml:" + std::to_string(at.line) + ":", 0), 0u);
}

TEST(SequenceValidator, AccelerationAboveTheStagesLimit) {
  const std::string text = one_run("record_length_s = 60\nrate_dps = 10\nrevolutions = 1\n",
                                   "[rig]\ntable_accel_dps2 = 2000\n");
  const ValidationReport r = validate(parse_campaign_string(text, "a.toml"), generous());
  const std::vector<Finding> e = errors_of(r);
  ASSERT_EQ(e.size(), 1u) << dump(r);
  EXPECT_EQ(e[0].where, find_pos(text, "2000"));
  EXPECT_NE(e[0].message.find("exceeds the stage's maximum acceleration 1000"), std::string::npos);
}

TEST(SequenceValidator, NegativeAndZeroDurations) {
  const std::string text = one_run(
      "record_length_s = 100\nphases = [\n"
      "  { kind = \"rest\", duration_s = -5 },\n"
      "  { kind = \"rotate\", rate_dps = 30, duration_s = 0 },\n"
      "  { kind = \"rest\", duration_s = 0 },\n"
      "]\n");
  const ValidationReport r = validate(parse_campaign_string(text, "n.toml"), generous());
  const std::vector<Finding> e = errors_of(r);
  ASSERT_EQ(e.size(), 2u) << dump(r);
  EXPECT_EQ(e[0].where, find_pos(text, "-5"));
  EXPECT_EQ(e[0].place, format_place("n.toml", find_pos(text, "-5")));
  EXPECT_EQ(e[0].phase, 0u);
  EXPECT_NE(e[0].message.find("rest duration -5 s is negative"), std::string::npos);
  EXPECT_EQ(e[1].phase, 1u);
  EXPECT_NE(e[1].message.find("rotation duration 0 s must be > 0"), std::string::npos);
  EXPECT_TRUE(has_message(r, Severity::kWarning, "a rest of 0 s does nothing")) << dump(r);
}

TEST(SequenceValidator, RevolutionsThatDoNotFitTheRecord) {
  // 13 turns at 18 °/s: 260 s cruise-equivalent + one ramp of 0.1 s = 260.1 s, from 100 s.
  const std::string text =
      one_run("record_length_s = 300\nrest_before_s = 100\nrate_dps = 18\nrevolutions = 13\n");
  const ValidationReport r = validate(parse_campaign_string(text, "f.toml"), generous());
  const std::vector<Finding> e = errors_of(r);
  ASSERT_EQ(e.size(), 1u) << dump(r);
  EXPECT_EQ(e[0].where, find_pos(text, "13"));
  EXPECT_EQ(e[0].phase, 1u);
  EXPECT_NE(e[0].message.find("13 revolutions at 18 °/s take 260.1 s (ramps at 180 °/s² "
                              "included)"),
            std::string::npos)
      << e[0].message;
  EXPECT_NE(e[0].message.find("ends at 360.1 s, after the record ends at 300 s"), std::string::npos)
      << e[0].message;
  // A faster ramp does not help enough; a longer record does.
  const std::string fits =
      one_run("record_length_s = 361\nrest_before_s = 100\nrate_dps = 18\nrevolutions = 13\n");
  EXPECT_TRUE(validate(parse_campaign_string(fits, "f.toml"), generous()).ok());
}

TEST(SequenceValidator, RotationValues) {
  const std::string text = one_run(
      "record_length_s = 1000\nphases = [\n"
      "  { kind = \"rest\", duration_s = 60 },\n"
      "  { kind = \"rotate\", rate_dps = 0, revolutions = 1 },\n"
      "  { kind = \"rotate\", rate_dps = 30, revolutions = -2 },\n"
      "  { kind = \"rotate\", rate_dps = 500, revolutions = 3 },\n"
      "  { kind = \"rotate\", rate_dps = 460, revolutions = 30 },\n"
      "  { kind = \"rotate\", rate_dps = 360, revolutions = 1 },\n"
      "]\n");
  ValidationOptions o = generous();
  const ValidationReport r = validate(parse_campaign_string(text, "r.toml"), o);
  EXPECT_TRUE(has_message(r, Severity::kError, "rate_dps = 0 °/s: a rotation needs")) << dump(r);
  EXPECT_TRUE(has_message(r, Severity::kError, "revolutions = -2 must be > 0 (the direction"));
  EXPECT_TRUE(has_message(r, Severity::kError, "rate_dps = 500 °/s saturates the gyro"));
  EXPECT_TRUE(has_message(r, Severity::kWarning, "within 10 % of the gyro's range"));
  // One turn at 360 °/s under 180 °/s² is a triangle peaking at √(360·180) ≈ 254.6 °/s.
  EXPECT_TRUE(has_message(r, Severity::kWarning, "the table peaks at 254.6 °/s")) << dump(r);
  EXPECT_EQ(errors_of(r).size(), 3u) << dump(r);
}

TEST(SequenceValidator, AccelerometerRangeAtTheMountingRadius) {
  // 360 °/s at 1 m: ω²r = 39.5 m/s² beyond ±4 g = 39.2 m/s².
  const std::string text =
      one_run("record_length_s = 500\nrest_before_s = 60\nrate_dps = 360\nrevolutions = 10\n",
              "[rig]\nmounting_radius_m = 1.0\n");
  const ValidationReport r = validate(parse_campaign_string(text, "a.toml"), generous());
  ASSERT_EQ(errors_of(r).size(), 1u) << dump(r);
  EXPECT_TRUE(has_message(r, Severity::kError, "saturates the accelerometer (±4 g)"));
  // The rig's 0.1 m would be fine, but the campaign's own value is used and differs: warned.
  ValidationOptions o = generous();
  o.rig_mounting = Mounting{};
  const ValidationReport r2 = validate(parse_campaign_string(text, "a.toml"), o);
  EXPECT_TRUE(has_message(r2, Severity::kWarning, "the rig configuration says 0.1 m"));
}

TEST(SequenceValidator, UnknownStageLimitsAreOneWarning) {
  const ValidationReport r = validate(parse_campaign_file(shipped("table4.toml")));
  EXPECT_TRUE(r.ok()) << dump(r);
  ASSERT_EQ(r.findings.size(), 1u) << dump(r);
  EXPECT_EQ(r.findings[0].severity, Severity::kWarning);
  EXPECT_NE(r.findings[0].message.find("the stage's limits are unknown"), std::string::npos);
}

TEST(SequenceValidator, ModuleStorage) {
  const Campaign c = parse_campaign_file(shipped("table4.toml"));
  // 600 s at ≈ 2175 B/s ≈ 1.305 MB per run.
  ValidationOptions o = generous();
  o.module = ModuleBudget{1'000'000, std::nullopt, {}};
  ValidationReport r = validate(c, o);
  EXPECT_EQ(errors_of(r).size(), 5u) << dump(r);
  EXPECT_TRUE(has_message(r, Severity::kError, "the run records about 1.3 MB (600 s)"));
  o.module = ModuleBudget{5'000'000, std::nullopt, {}};
  r = validate(c, o);
  EXPECT_TRUE(r.ok()) << dump(r);
  EXPECT_TRUE(has_message(r, Severity::kWarning, "the campaign records about 6.5 MB in total"));
  // A rate the module reports overrides the estimate.
  o.module = ModuleBudget{5'000'000, 100.0, {}};
  EXPECT_TRUE(validate(c, o).findings.empty()) << dump(validate(c, o));
}

TEST(SequenceValidator, BiasWindowAndSensorSettings) {
  const ValidationReport smoke = validate(parse_campaign_file(shipped("smoke.toml")), generous());
  EXPECT_TRUE(smoke.ok());
  EXPECT_TRUE(has_message(smoke, Severity::kWarning, "motion starts at 10 s")) << dump(smoke);

  const std::string text = one_run("phases = [{ kind = \"static\", hours = 1 }]\n",
                                   "[rig.sensor]\ngyro_range_dps = 300\nmag_read_rate_hz = 20\n"
                                   "mode = \"ACCGYRO\"\n");
  const ValidationReport r = validate(parse_campaign_string(text, "s.toml"), generous());
  ASSERT_EQ(errors_of(r).size(), 1u) << dump(r);
  EXPECT_EQ(errors_of(r)[0].where, find_pos(text, "300"));
  EXPECT_TRUE(has_message(r, Severity::kError, "is not a BNO055 setting; allowed: 2000, 1000"));
  EXPECT_TRUE(has_message(r, Severity::kWarning, "slower than its 25 Hz output"));
  EXPECT_TRUE(has_message(r, Severity::kWarning, "records no magnetometer"));
}

TEST(SequenceValidator, CampaignBuiltInCode) {
  Campaign c;
  c.metadata.name = "code";
  seq::Run run;
  run.name = "a";
  run.record_length_s = 30.0;
  run.phases = {Phase::rest(5.0), Phase::rotate_revolutions(90.0, 100.0), Phase::rest_until_end()};
  c.runs.push_back(run);
  c.on_failure.when_exhausted = FailureAction::kRetry;
  const ValidationReport r = validate(c, generous());
  // No positions: the place is the run/phase context.
  const std::vector<Finding> e = errors_of(r);
  ASSERT_EQ(e.size(), 2u) << dump(r);
  EXPECT_NE(e[0].message.find("retrying without end"), std::string::npos);
  EXPECT_EQ(e[1].context, "run 'a' phase 2");
  EXPECT_EQ(e[1].place, "");
  EXPECT_EQ(to_string(e[1]).rfind("error: run 'a' phase 2: 100 revolutions", 0), 0u)
      << to_string(e[1]);
}

TEST(StorageEstimate, TheDocumentedAssumption) {
  const SensorConfig s;
  // (18·100 + 12·25 + 7·1) B/s × 512/496.
  EXPECT_NEAR(recording_bytes_per_s(s), 2107.0 * 512.0 / 496.0, 1e-9);
  const SampleCounts n = expected_samples(s, 600.0);
  EXPECT_EQ(n.gyro, 60000u);
  EXPECT_EQ(n.acc, 60000u);
  EXPECT_EQ(n.mag, 15000u);  // only changed samples: the 25 Hz output, not the 40 Hz reads
  EXPECT_EQ(n.temperature, 600u);
  SensorConfig acc_gyro;
  acc_gyro.mode = SensorMode::kAccGyro;
  EXPECT_EQ(expected_samples(acc_gyro, 600.0).mag, 0u);
}

}  // namespace
}  // namespace imurig::seq
