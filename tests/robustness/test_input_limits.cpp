// Input limits (docs/robustness.md, "Limits", cases 27–40): sequence and rig files are read only
// from regular files of at most 1 MiB, and nested at most 32 deep, checked before toml++ parses
// (a file nested 50,000 deep used to overflow the stack inside it). The huge inputs are made here
// at run time; none is committed.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "sequences/rig_config.hpp"
#include "sequences/sequence_parser.hpp"
#include "sequences/source_pos.hpp"
#include "sequences/toml_limits.hpp"
#include "tests/robustness/robustness_support.hpp"

namespace imurig::robustness_test {
namespace {

constexpr int kDeep = 50'000;

std::string repeat(const std::string& s, int n) {
  std::string out;
  out.reserve(s.size() * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

std::string deep_dotted_key(int depth) {
  return "name = \"deep\"\n" + repeat("a.", depth - 1) + "a = 1\n";
}
std::string deep_header(int depth) {
  return "name = \"deep\"\n[" + repeat("a.", depth - 1) + "a]\nx = 1\n";
}
std::string deep_inline_table(int depth) {
  return "name = \"deep\"\nx = " + repeat("{a = ", depth) + "1" + repeat("}", depth) + "\n";
}
std::string deep_array(int depth) {
  return "name = \"deep\"\nx = " + repeat("[", depth) + "1" + repeat("]", depth) + "\n";
}

void expect_plan_refuses_nesting(const std::string& tag, const std::string& text, int line) {
  const fs::path dir = scratch_dir("deep_" + tag);
  const fs::path file = dir / (tag + ".toml");
  write_all(file, text);
  const RigResult r = run_rig("plan " + file.string());
  EXPECT_EQ(r.exit_code, 1) << tag << ": " << r.out << r.err;
  EXPECT_TRUE(contains(r.err, file.string() + ":" + std::to_string(line) + ":")) << tag << r.err;
  EXPECT_TRUE(contains(r.err, "nested deeper than 32 levels")) << tag << r.err;
}

TEST(InputLimits, PlanRefusesA50000DeepDottedKeyBeforeTomlParses) {
  expect_plan_refuses_nesting("dotted", deep_dotted_key(kDeep), 2);
}

TEST(InputLimits, PlanRefusesA50000DeepTableHeader) {
  expect_plan_refuses_nesting("header", deep_header(kDeep), 2);
}

TEST(InputLimits, PlanRefusesA50000DeepInlineTable) {
  expect_plan_refuses_nesting("inline", deep_inline_table(kDeep), 2);
}

TEST(InputLimits, PlanRefusesA50000DeepArray) {
  expect_plan_refuses_nesting("array", deep_array(kDeep), 2);
}

TEST(InputLimits, TheRigConfigurationHasTheSameLimits) {
  const fs::path dir = scratch_dir("deep_rig");
  write_all(dir / "rig.toml", "[turntable]\n" + repeat("a.", kDeep) + "a = 1\n");
  const RigResult r = run_rig("plan smoke --rig " + (dir / "rig.toml").string());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, (dir / "rig.toml").string() + ":2:")) << r.err;
  EXPECT_TRUE(contains(r.err, "nested deeper than 32 levels")) << r.err;
}

TEST(InputLimits, NestingUpTo32IsLeftToTheParserAndOneMoreIsRefused) {
  // 32 levels: toml++ parses it and the sequence parser reports the unknown key.
  try {
    seq::parse_campaign_string(deep_dotted_key(32), "ok32.toml");
    FAIL() << "an unknown key was accepted";
  } catch (const seq::ParseError& e) {
    EXPECT_TRUE(contains(e.message(), "unknown key 'a'")) << e.what();
  }
  try {
    seq::parse_campaign_string(deep_dotted_key(33), "deep33.toml");
    FAIL() << "33 levels were accepted";
  } catch (const seq::ParseError& e) {
    EXPECT_TRUE(contains(e.message(), "nested deeper than 32")) << e.what();
    EXPECT_EQ(e.pos().line, 2u);
  }
  // Arrays of inline tables as campaign files use them, strings and comments holding brackets.
  EXPECT_NO_THROW(seq::check_toml_limits(
      "a = [ { b = [1, 2] }, { c = \"[[[[{{{{\" } ] # ]]]] {{{{\n"
      "d = '''\n[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[\n'''\n[x.y.z]\nk.l = 1\n",
      "fine.toml"));
}

TEST(InputLimits, ASequenceFileLargerThanTheByteCapIsRefused) {
  const fs::path dir = scratch_dir("huge");
  const fs::path file = dir / "huge.toml";
  write_all(file, "name = \"huge\"\n" + repeat("# padding padding padding padding\n", 40'000));
  ASSERT_GT(fs::file_size(file), seq::kMaxTomlFileBytes);
  const RigResult r = run_rig("plan " + file.string());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, file.string() + ": error: larger than 1048576 bytes")) << r.err;
}

TEST(InputLimits, PlanOnDevicesEndsAtOnce) {
  for (const char* device : {"/dev/zero", "/dev/urandom"}) {
    const RigResult r = run_rig(std::string("plan ") + device, "timeout 60");
    EXPECT_EQ(r.exit_code, 1) << device << r.out << r.err;
    EXPECT_TRUE(contains(r.err, std::string(device) + ": error: not a regular file")) << r.err;
  }
}

TEST(InputLimits, RunOnADeviceEndsAtOnce) {
  const fs::path dir = scratch_dir("run_dev");
  const RigResult r =
      run_rig("run /dev/zero --sim --quiet --db " + (dir / "x.db").string(), "timeout 60");
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "rig: error: /dev/zero: not a regular file")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.db"));
}

TEST(InputLimits, PlanOnADirectorySaysSo) {
  const fs::path dir = scratch_dir("plan_dir");
  const RigResult r = run_rig("plan " + dir.string());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, dir.string() + ": error: is a directory")) << r.err;
  EXPECT_FALSE(contains(r.err, "needs a name")) << r.err;
}

TEST(InputLimits, RunRefusesAFifoInsteadOfWaitingOnIt) {
  const fs::path dir = scratch_dir("fifo");
  const fs::path fifo = dir / "seq.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const RigResult r = run_rig("plan " + fifo.string(), "timeout 60");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "not a regular file")) << r.err;
}

// The sequence-parser fuzz target's committed corpus, replayed in the normal build: every seed
// parses or throws ParseError naming its file; the deep-nesting seeds are refused by the limit.
TEST(InputLimits, TheSequenceParserFuzzCorpusOnlyEverThrowsParseErrors) {
  const fs::path dir =
      fs::path(IMURIG_TEST_DATA_DIR) / ".." / "fuzz" / "corpus" / "sequence_parser";
  int seeds = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const std::string text = slurp(e.path());
    ++seeds;
    for (int rig = 0; rig < 2; ++rig) {
      try {
        if (rig == 0) {
          (void)seq::parse_campaign_string(text, name);
        } else {
          (void)seq::parse_rig_config_string(text, name);
        }
      } catch (const seq::ParseError& err) {
        EXPECT_EQ(err.file(), name);
        if (name.rfind("deep_", 0) == 0) {
          EXPECT_TRUE(contains(err.message(), "nested deeper than 32")) << name << err.what();
        }
      } catch (const std::exception& other) {
        ADD_FAILURE() << name << ": not a ParseError: " << other.what();
      }
    }
  }
  EXPECT_GE(seeds, 20);
}

}  // namespace
}  // namespace imurig::robustness_test
