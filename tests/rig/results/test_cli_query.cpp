// `rig query`, `rig compare` and `rig db` through the built binary on the known database
// (results_test_db.hpp): output formats, literal filter values from the shell, the limits exit
// status, and errors that name what is wrong. The database is opened read-only: unchanged after.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "db/sha256.hpp"
#include "tests/rig/results/results_test_db.hpp"

namespace imurig::results {
namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class CliQuery : public ::testing::Test {
 protected:
  Result rig(const std::string& args) {
    const fs::path out = db_.dir() / "out.txt", err = db_.dir() / "err.txt";
    const std::string command = std::string(IMURIG_RIG_EXE) + " " + args + " --db " +
                                db_.path().string() + " > " + out.string() + " 2> " + err.string();
    const int status = std::system(command.c_str());
    return {WEXITSTATUS(status), slurp(out), slurp(err)};
  }
  test::ResultsTestDb db_;
};

TEST_F(CliQuery, RunsInEveryFormat) {
  const Result csv = rig("query runs --rate 90 --format csv");
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_EQ(std::count(csv.out.begin(), csv.out.end(), '\n'), 5);

  const Result json = rig("query runs --campaign \"it's; 100%\" --format json");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json rows = nlohmann::json::parse(json.out);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("run"), 5);
  EXPECT_EQ(rows[1].at("run"), 6);

  const Result jsonl =
      rig("query results --estimator eskf --where 'total_error_rmse_deg>1.5' "
          "--format jsonl");
  ASSERT_EQ(jsonl.exit_code, 0) << jsonl.err;
  std::istringstream lines(jsonl.out);
  std::string line;
  std::vector<int> runs;
  while (std::getline(lines, line)) runs.push_back(nlohmann::json::parse(line).at("run"));
  EXPECT_EQ(runs, (std::vector<int>{6}));  // eskf 270 °/s: 0.5 × 4 + 0.06

  const Result table = rig("query runs --status failed");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("stage stalled (FF ST)"), std::string::npos) << table.out;
  EXPECT_EQ(rig("query runs --module 'M%' --format csv").out.find('\n'),
            rig("query runs --module 'M%' --format csv").out.size() - 1);  // header only
}

TEST_F(CliQuery, CompareAndLimitsExitStatus) {
  const Result paper = rig("compare march --layout paper");
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  EXPECT_NE(paper.out.find("3 ESKF"), std::string::npos) << paper.out;
  EXPECT_NE(paper.out.find("RMSE(q_w)"), std::string::npos);

  const fs::path pass = db_.dir() / "pass.toml", fail = db_.dir() / "fail.toml";
  std::ofstream(pass) << "[[limit]]\nmetric = \"total_error_rmse_deg\"\nhigh = 100\n";
  std::ofstream(fail) << "[[limit]]\nmetric = \"total_error_rmse_deg\"\nestimators = [\"dcf\"]\n"
                         "marginal_high = 3\nhigh = 4.03\n";
  const Result ok = rig("compare --limits " + pass.string());
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.err.find("15 checks, 15 PASS, 0 MARGINAL, 0 FAIL: PASS"), std::string::npos)
      << ok.err;
  const Result bad = rig("compare --limits " + fail.string() + " --details --format csv");
  EXPECT_EQ(bad.exit_code, 1) << bad.err;
  // dcf: run 1 2.23 PASS, run 2 4.02 MARGINAL, runs 4, 5, 6 FAIL.
  EXPECT_NE(bad.err.find("5 checks, 1 PASS, 1 MARGINAL, 3 FAIL: FAIL"), std::string::npos)
      << bad.err;
  EXPECT_EQ(std::count(bad.out.begin(), bad.out.end(), '\n'), 6);

  const Result across = rig("compare --across firmware --metric q_rmse_z --estimator pcf");
  ASSERT_EQ(across.exit_code, 0) << across.err;
  EXPECT_NE(across.out.find("1.1.0"), std::string::npos);
}

TEST_F(CliQuery, ErrorsNameTheProblemAndTheDatabaseIsUnchanged) {
  const std::string before = db::sha256_hex(slurp(db_.path()));
  // A wrong option value is a usage error (2); a wrong limits file is a failed command (3).
  Result r = rig("query runs --rate fast");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--rate 'fast'"), std::string::npos) << r.err;
  r = rig("query results --where 'total<1'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'total': no such metric"), std::string::npos) << r.err;
  r = rig("compare --metric nope");
  EXPECT_EQ(r.exit_code, 2);
  const fs::path broken = db_.dir() / "broken.toml";
  std::ofstream(broken) << "[[limit]]\nmetric = \"total_error_rmse_deg\"\nhihg = 1\n";
  r = rig("compare --limits " + broken.string());
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("broken.toml:3"), std::string::npos) << r.err;
  EXPECT_EQ(db::sha256_hex(slurp(db_.path())), before);

  r = rig("db check");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("consistent (0 problems)"), std::string::npos);
}

}  // namespace
}  // namespace imurig::results
