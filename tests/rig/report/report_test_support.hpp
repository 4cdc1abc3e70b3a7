// Checks shared by the report tests: a database with one analysed rotation run (and optionally a
// static run) from the pipeline fixture, PNG/SVG validity, and the relative links of a page.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "db/store.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/io/text_file.hpp"
#include "tests/rig/analysis/stored_run_fixture.hpp"

namespace imurig::report::testing {

namespace fs = std::filesystem;

/// A fresh directory per test (pid and test name), removed by the caller's TearDown.
inline fs::path test_dir(const std::string& tag) {
  const fs::path dir =
      fs::temp_directory_path() / ("imurig_report_" + tag + "_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// The turning fixture stored as run `name` and analysed (every estimator, both init modes).
inline db::RunRecord stored_turning_run(db::Store& store, const std::string& name,
                                        bool store_estimates) {
  const analysis::testing::StoredRun run = analysis::testing::store_simulated(
      store, analysis::testing::turning_recording(), name, db::RunKind::kRotation, 90.0, 2.0,
      analysis::testing::kTurningRecordS);
  analysis::StoredRunOptions o;
  o.pipeline.threads = 2;
  o.store_estimates = store_estimates;
  analysis::analyse_stored_run(store, run.run, o);
  return *store.run(run.run);
}

inline db::RunRecord stored_static_run(db::Store& store) {
  const analysis::testing::StoredRun run =
      analysis::testing::store_simulated(store, analysis::testing::static_recording(), "static",
                                         db::RunKind::kStatic, 0.0, std::nullopt, 60.0);
  analysis::StoredRunOptions o;
  o.pipeline.threads = 2;
  analysis::analyse_stored_run(store, run.run, o);
  return *store.run(run.run);
}

inline std::string read_bytes(const fs::path& p) {
  return io::read_text_file(p);
}

inline std::uint32_t big_endian_u32(const std::string& s, std::size_t at) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at])) << 24) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + 1])) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + 2])) << 8) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + 3]));
}

/// A PNG: the 8-byte signature, then the IHDR chunk with width and height of at least min_px.
inline ::testing::AssertionResult valid_png(const fs::path& p, std::uint32_t min_px = 200) {
  const std::string b = read_bytes(p);
  if (b.size() < 33) return ::testing::AssertionFailure() << p << ": too short for a PNG";
  if (b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) {
    return ::testing::AssertionFailure() << p << ": no PNG signature";
  }
  if (b.compare(12, 4, "IHDR") != 0) return ::testing::AssertionFailure() << p << ": no IHDR";
  const std::uint32_t w = big_endian_u32(b, 16);
  const std::uint32_t h = big_endian_u32(b, 20);
  if (w < min_px || h < min_px) {
    return ::testing::AssertionFailure() << p << ": " << w << "x" << h << " px";
  }
  if (b.size() < 5000) return ::testing::AssertionFailure() << p << ": only " << b.size() << " B";
  return ::testing::AssertionSuccess();
}

/// An SVG document with plotted content: <svg ...> ... </svg> and path data of at least
/// min_path_chars characters in total (the plotted lines and points).
inline ::testing::AssertionResult valid_svg(const fs::path& p, std::size_t min_path_chars = 2000) {
  const std::string s = read_bytes(p);
  const std::size_t open = s.find("<svg");
  if (open == std::string::npos) return ::testing::AssertionFailure() << p << ": no <svg";
  if (s.rfind("</svg>") == std::string::npos || s.rfind("</svg>") < open) {
    return ::testing::AssertionFailure() << p << ": no closing </svg>";
  }
  // Plain scanning, not std::regex: libstdc++'s regex recurses once per character and overflows
  // the stack on the long path data of a real plot (seen under ASan).
  std::size_t path_chars = 0;
  for (std::size_t at = s.find("<path"); at != std::string::npos; at = s.find("<path", at + 1)) {
    const std::size_t end = s.find('>', at);
    if (end == std::string::npos) break;
    const std::string_view tag = std::string_view(s).substr(at, end - at);
    for (std::size_t d = tag.find("d="); d != std::string_view::npos; d = tag.find("d=", d + 1)) {
      if (d == 0 || !std::isspace(static_cast<unsigned char>(tag[d - 1])) || d + 2 >= tag.size()) {
        continue;
      }
      const char quote = tag[d + 2];
      if (quote != '"' && quote != '\'') continue;
      const std::size_t close = tag.find(quote, d + 3);
      if (close != std::string_view::npos) path_chars += close - (d + 3);
      break;
    }
  }
  if (path_chars < min_path_chars) {
    return ::testing::AssertionFailure()
           << p << ": only " << path_chars << " characters of path data";
  }
  return ::testing::AssertionSuccess();
}

/// Every src="..." and href="..." value of an HTML page (as written, entity &amp; undone).
inline std::vector<std::string> page_links(const std::string& html) {
  std::vector<std::string> out;
  for (const std::string_view name : {"src=\"", "href=\""}) {
    for (std::size_t at = html.find(name); at != std::string::npos; at = html.find(name, at + 1)) {
      if (at == 0 || !std::isspace(static_cast<unsigned char>(html[at - 1]))) continue;
      const std::size_t begin = at + name.size();
      const std::size_t close = html.find('"', begin);
      if (close == std::string::npos) break;
      std::string v = html.substr(begin, close - begin);
      for (std::size_t amp = v.find("&amp;"); amp != std::string::npos;
           amp = v.find("&amp;", amp + 1)) {
        v.replace(amp, 5, "&");
      }
      out.push_back(v);
    }
  }
  return out;
}

/// Every link of `page` is a relative path to an existing file (no scheme, no absolute path).
inline ::testing::AssertionResult links_resolve(const fs::path& page) {
  const std::vector<std::string> links = page_links(read_bytes(page));
  for (const std::string& l : links) {
    if (!l.empty() && l.front() == '#') {  // a section of the same page (the contents)
      if (read_bytes(page).find("id=\"" + l.substr(1) + "\"") == std::string::npos) {
        return ::testing::AssertionFailure() << page << ": no element with id '" << l << "'";
      }
      continue;
    }
    if (l.empty() || l.find(':') != std::string::npos || l.front() == '/') {
      return ::testing::AssertionFailure() << page << ": link '" << l << "' is not relative";
    }
    if (!fs::is_regular_file(page.parent_path() / l)) {
      return ::testing::AssertionFailure() << page << ": link '" << l << "' has no file";
    }
  }
  if (links.empty()) return ::testing::AssertionFailure() << page << ": no links at all";
  return ::testing::AssertionSuccess();
}

}  // namespace imurig::report::testing
