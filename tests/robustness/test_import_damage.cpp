// Import checks (docs/robustness.md, cases 63–70): `rig import` refuses a one-row CSV and a module
// recording (.bin) that the decoder does not mark complete — truncated to half, to an odd length,
// one byte short, a flipped bit, garbage after its end — unless --accept-damaged; such a run is
// then flagged wherever it is shown (rig query runs, rig query run, rig report). The recordings
// are made here by the simulated module and damaged at run time.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "tests/robustness/robustness_support.hpp"

namespace imurig::robustness_test {
namespace {

// One good recording from the simulated module, pulled and CRC-verified (made once).
const std::string& good_recording() {
  static const std::string bytes = [] {
    const fs::path dir = scratch_dir("bin_source");
    const std::string module = "module --port sim: --sim-dir " + (dir / "sd").string() + " ";
    RigResult r = run_rig(module + "record r1 --duration 3");
    if (r.exit_code != 0) ADD_FAILURE() << r.out << r.err;
    r = run_rig(module + "pull r1 --out " + (dir / "good.bin").string());
    if (r.exit_code != 0) ADD_FAILURE() << r.out << r.err;
    return slurp(dir / "good.bin");
  }();
  return bytes;
}

std::vector<std::pair<std::string, std::string>> damaged_recordings() {
  const std::string& good = good_recording();
  std::string flipped = good;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x10);
  return {
      {"half", good.substr(0, good.size() / 2)},
      {"odd_length", good.substr(0, (good.size() / 3) | 1)},
      {"one_byte_short", good.substr(0, good.size() - 1)},
      {"bit_flipped", flipped},
      {"garbage_7_bytes", good + "garbage"},
      {"garbage_block", good + std::string(512, '\x5a')},
  };
}

TEST(ImportDamage, ACompleteRecordingImports) {
  const fs::path dir = scratch_dir("bin_good");
  write_all(dir / "good.bin", good_recording());
  const RigResult r =
      run_rig("import " + (dir / "good.bin").string() + " --db " + (dir / "x.db").string());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_FALSE(contains(r.err, "damaged")) << r.err;
}

TEST(ImportDamage, EveryDamagedRecordingIsRefusedAndNothingIsStored) {
  const fs::path dir = scratch_dir("bin_damaged");
  for (const auto& [name, bytes] : damaged_recordings()) {
    const fs::path file = dir / (name + ".bin");
    write_all(file, bytes);
    const RigResult r = run_rig("import " + file.string() + " --db " + (dir / "x.db").string());
    EXPECT_EQ(r.exit_code, 3) << name << ": " << r.out << r.err;
    EXPECT_TRUE(contains(r.err, file.string() + ": ")) << name << r.err;
    EXPECT_TRUE(contains(r.err, "nothing stored")) << name << r.err;
    EXPECT_TRUE(contains(r.err, "damaged") || contains(r.err, "does not decode") ||
                contains(r.err, "decodes to samples"))
        << name << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.db")) << name;
  }
}

TEST(ImportDamage, AcceptDamagedStoresTheRunFlaggedEverywhereItIsShown) {
  const fs::path dir = scratch_dir("bin_accept");
  const fs::path file = dir / "short.bin";
  write_all(file, good_recording().substr(0, good_recording().size() - 1));
  const std::string db = " --db " + (dir / "x.db").string();
  RigResult r = run_rig("import " + file.string() + " --accept-damaged" + db);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "flagged: damaged recording")) << r.err;

  r = run_rig("query runs --format csv" + db);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "DAMAGED RECORDING (")) << r.out;

  r = run_rig("query run last" + db);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "recording_damaged")) << r.out;

  r = run_rig("report last --threads 1 --out " + (dir / "report").string() + db);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string html = slurp(dir / "report" / "index.html");
  EXPECT_TRUE(contains(html, "recording damaged")) << html.substr(0, 2000);
  EXPECT_TRUE(contains(html, "DAMAGED RECORDING (")) << html.substr(0, 2000);
}

TEST(ImportDamage, AOneRowCsvIsRefused) {
  const fs::path dir = scratch_dir("csv_one_row");
  const RigResult r =
      run_rig("import " + corpus("one_row.csv").string() + " --db " + (dir / "x.db").string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, corpus("one_row.csv").string() +
                                  ": 1 gyro sample; a recording needs at least 2 gyro samples"))
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.db"));
  const RigResult ok =
      run_rig("import " + corpus("good.csv").string() + " --db " + (dir / "x.db").string());
  EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;
}

}  // namespace
}  // namespace imurig::robustness_test
