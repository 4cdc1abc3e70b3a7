// The run report in a real headless browser (Debian's chromium) with a 1280 px wide window: the
// page loads from the file system, every <img> loads (complete with a natural width), no element
// reaches past the window's width (nothing to scroll sideways), and the console stays silent. The
// page itself has no script; the check copies it with a small inline script that marks each image
// and each too-wide element after the load event, and reads the marks back from --dump-dom. A
// page with a missing image and one with a too-wide element are checked too, so the check is
// shown to catch both. A screenshot at 1280 px is taken as well (a valid PNG 1280 px wide; kept
// at $IMURIG_REPORT_SCREENSHOT when that is set, for a person to look at). Without chromium the
// test fails (CI installs it: scripts/setup.sh); $IMURIG_CHROMIUM overrides the program.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdint>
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

constexpr int kWindowWidthPx = 1280;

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
  var width = document.documentElement.clientWidth, wide = [];
  var all = document.body.getElementsByTagName("*");
  for (var j = 0; j < all.length; ++j) {
    var r = all[j].getBoundingClientRect();
    if (r.right > width + 0.5 || r.left < -0.5) wide.push(all[j].tagName.toLowerCase());
  }
  document.body.setAttribute("data-viewport", String(width));
  document.body.setAttribute("data-scroll-width", String(document.documentElement.scrollWidth));
  document.body.setAttribute("data-too-wide", wide.length + ":" + wide.slice(0, 8).join(","));
});
</script>
)";

std::string attribute(const std::string& dom, const std::string& name) {
  const std::string key = name + "=\"";
  const std::size_t at = dom.find(key);
  if (at == std::string::npos) return "(missing)";
  const std::size_t begin = at + key.size();
  return dom.substr(begin, dom.find('"', begin) - begin);
}

std::string chromium_command(const fs::path& work, const std::string& action,
                             const std::string& window) {
  return "timeout 30 '" + chromium_program() +
         "' --headless=new --no-sandbox --disable-gpu --no-first-run --hide-scrollbars "
         "--enable-logging=stderr --v=0 --user-data-dir='" +
         (work / "profile").string() + "' --window-size=" + window +
         " --virtual-time-budget=5000 " + action;
}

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
  const std::string cmd =
      chromium_command(work, "--dump-dom 'file://" + fs::absolute(check).string() + "'",
                       std::to_string(kWindowWidthPx) + ",900") +
      " 2>'" + err.string() + "'";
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

// A screenshot of `page` in a 1280 px wide, `height_px` tall window.
fs::path screenshot(const fs::path& page, const fs::path& work, int height_px) {
  const fs::path png = work / "report-1280.png";
  const std::string cmd =
      chromium_command(
          work, "--screenshot='" + png.string() + "' 'file://" + fs::absolute(page).string() + "'",
          std::to_string(kWindowWidthPx) + "," + std::to_string(height_px)) +
      " >/dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return png;
}

TEST(ReportBrowserTest, PageLoadsFitsAt1280PxWithEveryImageAndNoConsoleMessages) {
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
  // Per mode: yaw and pitch (whole and first revolutions), error, acc, 2 bias; + mag circle.
  ASSERT_EQ(images, 2u * 8u + 1u);

  const BrowserResult ok = check_in_browser(index, dir);
  EXPECT_EQ(ok.status, 0) << ok.dom.substr(0, 500);
  EXPECT_NE(
      ok.dom.find("data-images=\"" + std::to_string(images) + "/" + std::to_string(images) + "\""),
      std::string::npos)
      << "not every image loaded";
  EXPECT_EQ(count(ok.dom, "data-loaded=\"1\""), images);
  EXPECT_EQ(count(ok.dom, "data-loaded=\"0\""), 0u);
  EXPECT_TRUE(ok.console.empty()) << "console messages:\n" << ok.console;
  EXPECT_EQ(attribute(ok.dom, "data-viewport"), std::to_string(kWindowWidthPx));
  EXPECT_EQ(attribute(ok.dom, "data-too-wide"), "0:") << "elements wider than the window";
  EXPECT_EQ(attribute(ok.dom, "data-scroll-width"), std::to_string(kWindowWidthPx));

  const fs::path shot = screenshot(index, dir, 3000);
  EXPECT_TRUE(testing::valid_png(shot, 1000));
  EXPECT_EQ(testing::big_endian_u32(testing::read_bytes(shot), 16),
            static_cast<std::uint32_t>(kWindowWidthPx));
  if (const char* keep = std::getenv("IMURIG_REPORT_SCREENSHOT"); keep != nullptr && *keep) {
    fs::copy_file(shot, keep, fs::copy_options::overwrite_existing);
  }

  // The check catches a missing image: remove one figure and look again.
  const fs::path figures = index.parent_path() / figure_dir;
  fs::remove(figures / "yaw_paper.svg");
  const BrowserResult broken = check_in_browser(index, dir);
  EXPECT_EQ(count(broken.dom, "data-loaded=\"0\""), 1u);
  EXPECT_EQ(count(broken.dom, "data-loaded=\"1\""), images - 1);

  // And a table wider than the window: a row of unbreakable cells.
  std::string html = io::read_text_file(index);
  html.insert(html.rfind("</body>"), "<table><tr><td style=\"white-space:nowrap\">" +
                                         std::string(400, 'W') + "</td></tr></table>\n");
  io::write_text_file(index, html);
  const BrowserResult wide = check_in_browser(index, dir);
  EXPECT_NE(attribute(wide.dom, "data-too-wide").substr(0, 2), "0:");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imurig::report
