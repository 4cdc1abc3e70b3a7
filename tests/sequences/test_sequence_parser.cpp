// The sequence parser: the shipped campaigns as the paper describes them, defaults and
// inheritance, and structure errors that name file, line and column.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <string>

#include "sequences/sequence_parser.hpp"
#include "sequences/sequence_validator.hpp"
#include "sequences/suggest.hpp"
#include "tests/sequences/sequence_test_support.hpp"

namespace imurig::seq {
namespace {

using test::find_pos;
using test::shipped;

// Parses `text` as "t.toml" and returns the ParseError it must throw.
ParseError parse_error_of(const std::string& text) {
  try {
    parse_campaign_string(text, "t.toml");
  } catch (const ParseError& e) {
    return e;
  }
  ADD_FAILURE() << "no ParseError for:\n" << text;
  return ParseError("", {}, "");
}

TEST(SequenceParser, Table4IsThePapersFiveRuns) {
  const Campaign c = parse_campaign_file(shipped("table4.toml"));
  EXPECT_EQ(c.metadata.name, "table4");
  ASSERT_EQ(c.runs.size(), 5u);
  const double rates[] = {18, 36, 90, 180, 270};
  const double revs[] = {13, 25, 65, 120, 180};
  for (std::size_t i = 0; i < 5; ++i) {
    const seq::Run& r = c.runs[i];
    SCOPED_TRACE(r.name);
    ASSERT_TRUE(r.record_length_s.has_value());
    EXPECT_EQ(*r.record_length_s, 600.0);  // 10-minute records
    ASSERT_EQ(r.phases.size(), 3u);
    EXPECT_EQ(r.phases[0].kind, Phase::Kind::kRest);
    EXPECT_EQ(r.phases[0].duration_s, 100.0);  // rotation after ~100 s
    EXPECT_EQ(r.phases[1].kind, Phase::Kind::kRotateRevolutions);
    EXPECT_EQ(r.phases[1].rate_dps, rates[i]);
    EXPECT_EQ(r.phases[1].revolutions, revs[i]);
    EXPECT_EQ(r.phases[2].kind, Phase::Kind::kRestUntilEnd);
  }
  EXPECT_EQ(c.runs[0].name, "run1-18dps");
  EXPECT_EQ(c.runs[4].name, "run5-270dps");
  // Rig settings are the paper's Table 1 defaults and our 180 °/s².
  EXPECT_EQ(c.rig.table_accel_dps2, 180.0);
  EXPECT_EQ(c.rig.sensor.gyro_range_dps, 500.0);
  EXPECT_EQ(c.rig.sensor.mag_output_rate_hz, 25.0);
  EXPECT_EQ(c.rig.sensor.mag_read_rate_hz, 40.0);
  EXPECT_EQ(c.rig.sensor.mode, SensorMode::kAmg);
}

TEST(SequenceParser, OtherShippedCampaigns) {
  const Campaign sim = parse_campaign_file(shipped("simulation6.toml"));
  ASSERT_EQ(sim.runs.size(), 6u);
  EXPECT_EQ(sim.runs[5].phases[1].rate_dps, 360.0);
  EXPECT_EQ(sim.runs[5].phases[1].revolutions, 220.0);

  const Campaign allan = parse_campaign_file(shipped("allan-static.toml"));
  ASSERT_EQ(allan.runs.size(), 1u);
  ASSERT_EQ(allan.runs[0].phases.size(), 1u);
  EXPECT_EQ(allan.runs[0].phases[0].kind, Phase::Kind::kStatic);
  EXPECT_EQ(allan.runs[0].phases[0].duration_s, 7.0 * 3600.0);
  EXPECT_FALSE(allan.runs[0].record_length_s.has_value());  // as long as its phase
  EXPECT_TRUE(allan.runs[0].is_static());

  const Campaign smoke = parse_campaign_file(shipped("smoke.toml"));
  ASSERT_EQ(smoke.runs.size(), 1u);
  EXPECT_EQ(*smoke.runs[0].record_length_s, 30.0);
  EXPECT_EQ(smoke.on_failure.action, FailureAction::kRetry);
  EXPECT_EQ(smoke.on_failure.retries, 1);
  EXPECT_EQ(smoke.on_failure.when_exhausted, FailureAction::kStop);
}

TEST(SequenceParser, EveryShippedCampaignParsesAndValidates) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(IMURIG_SEQUENCES_DIR)) {
    const std::filesystem::path p = entry.path();
    if (p.extension() != ".toml" || p.filename().string().rfind("rig.", 0) == 0) continue;
    SCOPED_TRACE(p.string());
    const Campaign c = parse_campaign_file(p);
    ValidationOptions o;
    o.stage = StageLimits{720.0, 1000.0};
    o.module = ModuleBudget{1'000'000'000, std::nullopt, {}};
    const ValidationReport report = validate(c, o);
    EXPECT_TRUE(report.ok());
    // No warnings either, except the one smoke.toml accepts: its short run moves inside the
    // paper's 60 s bias window.
    for (const Finding& f : report.findings) {
      const bool accepted = p.filename() == "smoke.toml" &&
                            f.message.find("motion starts at 10 s") != std::string::npos;
      if (!accepted) ADD_FAILURE() << to_string(f);
    }
    ++count;
  }
  EXPECT_EQ(count, 4);  // table4, simulation6, allan-static, smoke
}

TEST(SequenceParser, ShippedNamesResolve) {
  EXPECT_EQ(resolve_campaign_path("table4"), shipped("table4.toml"));
  EXPECT_EQ(resolve_campaign_path("smoke.toml"), shipped("smoke.toml"));
  EXPECT_EQ(resolve_campaign_path("no/such.toml"), std::filesystem::path("no/such.toml"));
}

TEST(SequenceParser, MalformedTomlNamesLineAndColumn) {
  const std::string text = "name = \"x\"\nruns = [\n  { name = \"a\", rate_dps = 18 \n";
  const ParseError e = parse_error_of(text);
  EXPECT_EQ(e.file(), "t.toml");
  EXPECT_EQ(e.pos().line, 3u);
  EXPECT_GT(e.pos().column, 0u);
  EXPECT_EQ(std::string(e.what()).rfind("t.toml:3:", 0), 0u) << e.what();
  EXPECT_NE(std::string(e.what()).find("invalid TOML"), std::string::npos);
}

TEST(SequenceParser, UnknownKeySuggestsTheClosest) {
  const std::string text =
      "name = \"x\"\n"
      "[[runs]]\n"
      "name = \"a\"\n"
      "record_length_s = 600\n"
      "rate_dps = 18\n"
      "revolution = 13\n";
  const ParseError e = parse_error_of(text);
  EXPECT_EQ(e.pos(), find_pos(text, "revolution ="));
  EXPECT_NE(e.message().find("unknown key 'revolution' in run 'a'"), std::string::npos)
      << e.message();
  EXPECT_NE(e.message().find("did you mean 'revolutions'?"), std::string::npos) << e.message();
  EXPECT_EQ(std::string(e.what()).rfind("t.toml:6:1: ", 0), 0u) << e.what();
}

TEST(SequenceParser, UnknownKeysEverywhere) {
  // Top level, with a transposition.
  ParseError e = parse_error_of("name = \"x\"\nnmae = 1\nruns = []\n");
  EXPECT_NE(e.message().find("unknown key 'nmae'"), std::string::npos) << e.message();
  // A key of a rotate phase, and the first one in file order wins.
  const std::string phase =
      "name = \"x\"\n[[runs]]\nname = \"a\"\nphases = [{ kind = \"rotate\", rate_dps = 9, "
      "revs = 2, zz = 1 }]\n";
  e = parse_error_of(phase);
  EXPECT_EQ(e.pos(), find_pos(phase, "revs"));
  EXPECT_NE(e.message().find("did you mean 'revolutions'?"), std::string::npos) << e.message();
  // An unknown phase kind.
  e = parse_error_of("name = \"x\"\n[[runs]]\nname = \"a\"\nphases = [{ kind = \"rotat\" }]\n");
  EXPECT_NE(e.message().find("unknown phase kind 'rotat'"), std::string::npos) << e.message();
  EXPECT_NE(e.message().find("did you mean 'rotate'?"), std::string::npos);
  // No close match: the known keys are listed.
  e = parse_error_of("name = \"x\"\n[rig]\nwobble = 3\n[[runs]]\nname = \"a\"\n");
  EXPECT_NE(e.message().find("expected one of: table_accel_dps2"), std::string::npos)
      << e.message();
  // A truncated key.
  e = parse_error_of("name = \"x\"\n[rig.sensor]\ngyro_range = 500\n");
  EXPECT_NE(e.message().find("did you mean 'gyro_range_dps'?"), std::string::npos) << e.message();
}

TEST(SequenceParser, TopLevelKeyAfterATableHeader) {
  const std::string text =
      "name = \"x\"\n[defaults]\nrecord_length_s = 60\nruns = [{ name = \"a\" }]\n";
  const ParseError e = parse_error_of(text);
  EXPECT_EQ(e.pos(), find_pos(text, "runs ="));
  EXPECT_NE(e.message().find("'runs' is a top-level key but is written inside [defaults]"),
            std::string::npos)
      << e.message();
  EXPECT_NE(e.message().find("or write [[runs]] tables"), std::string::npos);
}

TEST(Suggest, EditDistanceAndAbbreviations) {
  EXPECT_EQ(edit_distance("rate_pds", "rate_dps"), 1u);  // a transposition is one edit
  EXPECT_EQ(edit_distance("revolution", "revolutions"), 1u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  using namespace std::string_view_literals;
  const std::array keys{"rate_dps"sv, "revolutions"sv, "record_length_s"sv};
  EXPECT_EQ(closest_match("rate", keys), "rate_dps");
  EXPECT_EQ(closest_match("revs", keys), "revolutions");
  EXPECT_EQ(closest_match("record_lenght_s", keys), "record_length_s");
  EXPECT_FALSE(closest_match("runs", keys).has_value());
  EXPECT_FALSE(closest_match("zz", keys).has_value());
  EXPECT_EQ(suggestion_suffix("zz", keys),
            "; expected one of: rate_dps, revolutions, record_length_s");
}

TEST(SequenceParser, WrongTypesNameTheValue) {
  const std::string text =
      "name = \"x\"\n[[runs]]\nname = \"a\"\nrecord_length_s = 60\nrate_dps = \"fast\"\n"
      "revolutions = 1\n";
  const ParseError e = parse_error_of(text);
  EXPECT_EQ(e.pos(), find_pos(text, "\"fast\""));
  EXPECT_NE(e.message().find("'rate_dps' of run 'a' must be a number, not a string"),
            std::string::npos)
      << e.message();
  const ParseError f = parse_error_of("name = \"x\"\n[on_failure]\nretries = 1.5\n");
  EXPECT_NE(f.message().find("must be an integer, not a floating-point number"), std::string::npos);
}

TEST(SequenceParser, DefaultsAndBaseInheritance) {
  const std::string text = R"(name = "inherit"
[defaults]
record_length_s = 300
rest_before_s = 60

[[runs]]
name = "slow"
rate_dps = 18
revolutions = 4

[[runs]]
name = "fast"
base = "slow"
rate_dps = 90

[[runs]]
name = "timed"
base = "fast"
rotate_s = 30

[[runs]]
name = "custom"
base = "slow"
record_length_s = 120
phases = [
  { kind = "rest", duration_s = 70 },
  { kind = "rotate", rate_dps = -45, duration_s = 20 },
  { kind = "rest_until_end" },
]
)";
  const Campaign c = parse_campaign_string(text, "t.toml");
  ASSERT_EQ(c.runs.size(), 4u);
  // slow: defaults + own.
  EXPECT_EQ(*c.runs[0].record_length_s, 300.0);
  EXPECT_EQ(c.runs[0].phases[0].duration_s, 60.0);
  EXPECT_EQ(c.runs[0].phases[1].revolutions, 4.0);
  // fast: slow's revolutions at its own rate.
  EXPECT_EQ(c.runs[1].base, "slow");
  EXPECT_EQ(c.runs[1].phases[1].kind, Phase::Kind::kRotateRevolutions);
  EXPECT_EQ(c.runs[1].phases[1].rate_dps, 90.0);
  EXPECT_EQ(c.runs[1].phases[1].revolutions, 4.0);
  // timed: rotate_s replaces the inherited revolutions.
  EXPECT_EQ(c.runs[2].phases[1].kind, Phase::Kind::kRotateFor);
  EXPECT_EQ(c.runs[2].phases[1].duration_s, 30.0);
  EXPECT_EQ(c.runs[2].phases[1].rate_dps, 90.0);
  // custom: its phases replace the compact form it inherits; record length overridden.
  ASSERT_EQ(c.runs[3].phases.size(), 3u);
  EXPECT_EQ(*c.runs[3].record_length_s, 120.0);
  EXPECT_EQ(c.runs[3].phases[1].rate_dps, -45.0);
  EXPECT_EQ(c.runs[3].phases[1].where, find_pos(text, "{ kind = \"rotate\""));
  EXPECT_EQ(c.runs[3].phases[1].rate_where, find_pos(text, "-45"));
  // Inherited values keep the place they were written.
  EXPECT_EQ(c.runs[1].record_length_where, find_pos(text, "300"));
}

TEST(SequenceParser, InheritanceErrors) {
  ParseError e = parse_error_of(
      "name = \"x\"\n[[runs]]\nname = \"a\"\nbase = \"b\"\n[[runs]]\nname = \"b\"\nbase = \"a\"\n");
  EXPECT_NE(e.message().find("inherits from itself"), std::string::npos) << e.message();
  e = parse_error_of(
      "name = \"x\"\n[[runs]]\nname = \"slow\"\nrecord_length_s = 9\nrate_dps = 1\n"
      "revolutions = 1\n[[runs]]\nname = \"b\"\nbase = \"slwo\"\n");
  EXPECT_NE(e.message().find("base run 'slwo' does not exist (did you mean 'slow'?)"),
            std::string::npos)
      << e.message();
  EXPECT_EQ(e.pos().line, 9u);
  e = parse_error_of("name = \"x\"\n[[runs]]\nname = \"a\"\n[[runs]]\nname = \"a\"\n");
  EXPECT_NE(e.message().find("run name 'a' is used twice (first at line 3)"), std::string::npos)
      << e.message();
}

TEST(SequenceParser, ContradictionsAndMissingKeys) {
  ParseError e = parse_error_of(
      "name = \"x\"\n[[runs]]\nname = \"a\"\nrate_dps = 5\nphases = [{ kind = \"rest\", "
      "duration_s = 1 }]\n");
  EXPECT_NE(e.message().find("'rate_dps' cannot be combined with 'phases'"), std::string::npos)
      << e.message();
  e = parse_error_of(
      "name = \"x\"\n[[runs]]\nname = \"a\"\nrate_dps = 5\nrevolutions = 1\nrotate_s = 3\n");
  EXPECT_NE(e.message().find("exclude each other"), std::string::npos);
  EXPECT_EQ(e.pos().line, 6u);
  e = parse_error_of("name = \"x\"\n[[runs]]\nname = \"a\"\nrate_dps = 5\nrevolutions = 1\n");
  EXPECT_NE(e.message().find("needs record_length_s"), std::string::npos) << e.message();
  e = parse_error_of("name = \"x\"\n[[runs]]\nname = \"a\"\nrate_dps = 5\n");
  EXPECT_NE(e.message().find("rate_dps needs 'revolutions' or 'rotate_s'"), std::string::npos);
  e = parse_error_of("name = \"x\"\n[[runs]]\nname = \"a\"\n");
  EXPECT_NE(e.message().find("has no phases"), std::string::npos);
  e = parse_error_of(
      "name = \"x\"\n[[runs]]\nname = \"a\"\nrecord_length_s = 9\nphases = [{ kind = "
      "\"rest_until_end\" }, { kind = \"rest\", duration_s = 1 }]\n");
  EXPECT_NE(e.message().find("rest_until_end must be the last phase"), std::string::npos);
  e = parse_error_of(
      "name = \"x\"\n[[runs]]\nname = \"a\"\nphases = [{ kind = \"rotate\", rate_dps = 9, "
      "revolutions = 1, duration_s = 3 }]\n");
  EXPECT_NE(e.message().find("needs exactly one of 'revolutions' and 'duration_s'"),
            std::string::npos);
  e = parse_error_of("runs = []\n");
  EXPECT_NE(e.message().find("needs a name"), std::string::npos);
  e = parse_error_of("name = \"x\"\n");
  EXPECT_NE(e.message().find("has no runs"), std::string::npos);
  e = parse_error_of("format = 2\nname = \"x\"\n");
  EXPECT_NE(e.message().find("newer than imurig"), std::string::npos);
  e = parse_error_of("name = \"x\"\n[on_failure]\naction = \"skip\"\nretries = 3\n");
  EXPECT_NE(e.message().find("applies only to action = \"retry\""), std::string::npos);
  e = parse_error_of("name = \"x\"\n[on_failure]\naction = \"retyr\"\n");
  EXPECT_NE(e.message().find("did you mean 'retry'?"), std::string::npos);
}

TEST(SequenceParser, RigSettings) {
  const std::string text = R"(name = "x"
[rig]
table_accel_dps2 = 360
mounting_radius_m = 0.2
mounting_orientation = { roll_deg = 0, yaw_deg = 90 }
[rig.sensor]
gyro_range_dps = 1000
mode = "ACCGYRO"
[[runs]]
name = "a"
phases = [{ kind = "static", duration_s = 60 }]
)";
  const Campaign c = parse_campaign_string(text, "t.toml");
  EXPECT_EQ(c.rig.table_accel_dps2, 360.0);
  EXPECT_EQ(*c.rig.mounting_radius_m, 0.2);
  EXPECT_EQ(c.rig.mounting_orientation->yaw_deg, 90.0);
  EXPECT_EQ(c.rig.mounting_orientation->roll_deg, 0.0);
  EXPECT_EQ(c.rig.sensor.gyro_range_dps, 1000.0);
  EXPECT_EQ(c.rig.sensor.mode, SensorMode::kAccGyro);
  EXPECT_EQ(c.where("rig.sensor.gyro_range_dps"), find_pos(text, "1000"));
  EXPECT_EQ(c.runs[0].phases[0].kind, Phase::Kind::kStatic);
  EXPECT_EQ(c.runs[0].phases[0].duration_s, 60.0);

  ParseError e = parse_error_of("name = \"x\"\n[rig.sensor]\nmode = \"AMGG\"\n");
  EXPECT_NE(e.message().find("did you mean 'AMG'?"), std::string::npos) << e.message();
  e = parse_error_of("name = \"x\"\n[rig]\nmounting_orientation = \"chip-upp\"\n");
  EXPECT_NE(e.message().find("did you mean 'chip-up'?"), std::string::npos) << e.message();
}

TEST(SequenceParser, MissingFileIsNamed) {
  try {
    parse_campaign_file("/nonexistent/campaign.toml");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/campaign.toml: cannot open"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace imurig::seq
