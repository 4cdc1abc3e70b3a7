// The run report in a real headless browser (Debian's chromium): the page loads from the file
// system, every <img> loads (complete with a natural width), and the console stays silent. The
// page itself has no script; the check copies it with a small inline script that marks each image
// after the load event, and reads the marks back from --dump-dom. A page with a missing image is
// checked too, so the check is shown to catch one. Without chromium the test fails (CI installs
// it: scripts/setup.sh); $IMURIG_CHROMIUM overrides the program.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include "db/store.hpp"
#include "rig/io/text_file.hpp"
#include "rig/report/run_report.hpp"
#include "tests/rig/report/report_test_support.hpp"

namespace imurig::report {
namespace {

namespace fs = std::filesystem;

std::string chromium_program() {
  const char* env = std::getenv("IMURIG_CHROMIUM");
  return env != nullptr && *env != '\0' ? env : "chromium";
}

bool program_exists(const std::string& program) {
  const std::string cmd = "command -v '" + program + "' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

constexpr const char* kCheckScript = R"(<script>
window.addEventListener("load", function () {
  var ok = 0;
  for (var i = 0; i < document.images.length; ++i) {
    var img = document.images[i];
    var loaded = img.complete && img.naturalWidth > 0;
    img.setAttribute("data-loaded", loaded ? "1" : "0");
    if (loaded) ++ok;
  }
  document.body.setAttribute("data-images", ok + "/" + document.images.length);
});
</script>
)";

struct BrowserResult {
  int status = -1;
  std::string dom;
  std::string console;  // chromium's "CONSOLE" log lines
};

// Writes a copy of `page` with the check script and dumps its DOM after the load event.
BrowserResult check_in_browser(const fs::path& page, const fs::path& work) {
  std::string html = io::read_text_file(page);
  const std::size_t body_end = html.rfind("</body>");
  EXPECT_NE(body_end, std::string::npos);
  html.insert(body_end, kCheckScript);
  const fs::path check = page.parent_path() / ("browser-check-" + page.filename().string());
  io::write_text_file(check, html);
  const fs::path err = work / "chromium.stderr";
  const std::string cmd = "timeout 20 '" + chromium_program() +
                          "' --headless=new --no-sandbox --disable-gpu --no-first-run "
                          "--enable-logging=stderr --v=0 --user-data-dir='" +
                          (work / "profile").string() +
                          "' --virtual-time-budget=5000 --dump-dom 'file://" +
                          fs::absolute(check).string() + "' 2>'" + err.string() + "'";
  BrowserResult r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.dom.append(buf, n);
  const int raw = ::pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  const std::string log = io::read_text_file(err);
  // Line by line, not std::regex (libstdc++'s regex recursion overflows on long lines).
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("CONSOLE") != std::string::npos) r.console += line + "\n";
  }
  fs::remove(check);
  return r;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(ReportBrowserTest, PageLoadsWithEveryImageAndNoConsoleMessages) {
  ASSERT_TRUE(program_exists(chromium_program()))
      << "'" << chromium_program()
      << "' is not installed: the report's browser check needs Debian's chromium "
         "(apt-get install chromium; scripts/setup.sh installs it) or $IMURIG_CHROMIUM";
  const fs::path dir = testing::test_dir("browser");
  std::size_t images = 0;
  fs::path index;
  std::string figure_dir;
  {
    db::Store store(dir / "rig.db");
    const db::RunRecord run = testing::stored_turning_run(store, "rate-90", false);
    ReportOptions options;
    options.estimators = {"dcf", "eskf"};
    index = write_run_report(store, run, dir / "out", options).index;
    figure_dir = run_figure_dir(run);
  }
  images = count(io::read_text_file(index), "<img ");
  ASSERT_GE(images, 11u);  // yaw, pitch, acc, 2 bias per mode + mag circle

  const BrowserResult ok = check_in_browser(index, dir);
  EXPECT_EQ(ok.status, 0) << ok.dom.substr(0, 500);
  EXPECT_NE(
      ok.dom.find("data-images=\"" + std::to_string(images) + "/" + std::to_string(images) + "\""),
      std::string::npos)
      << "not every image loaded";
  EXPECT_EQ(count(ok.dom, "data-loaded=\"1\""), images);
  EXPECT_EQ(count(ok.dom, "data-loaded=\"0\""), 0u);
  EXPECT_TRUE(ok.console.empty()) << "console messages:\n" << ok.console;

  // The check catches a missing image: remove one figure and look again.
  const fs::path figures = index.parent_path() / figure_dir;
  fs::remove(figures / "yaw_paper.svg");
  const BrowserResult broken = check_in_browser(index, dir);
  EXPECT_EQ(count(broken.dom, "data-loaded=\"0\""), 1u);
  EXPECT_EQ(count(broken.dom, "data-loaded=\"1\""), images - 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imurig::report
