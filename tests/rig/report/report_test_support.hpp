// Checks shared by the report tests: a database with one analysed rotation run (and optionally a
// static run) from the pipeline fixture, PNG/SVG validity, and the relative links of a page.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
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
  std::size_t path_chars = 0;
  const std::regex d_attr(R"re(<path[^>]*\sd=['"]([^'"]*)['"])re");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), d_attr); it != std::sregex_iterator();
       ++it) {
    path_chars += (*it)[1].length();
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
  const std::regex attr(R"re(\s(?:src|href)="([^"]*)")re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), attr); it != std::sregex_iterator();
       ++it) {
    std::string v = (*it)[1].str();
    for (std::size_t at = v.find("&amp;"); at != std::string::npos; at = v.find("&amp;", at + 1)) {
      v.replace(at, 5, "&");
    }
    out.push_back(v);
  }
  return out;
}

/// Every link of `page` is a relative path to an existing file (no scheme, no absolute path).
inline ::testing::AssertionResult links_resolve(const fs::path& page) {
  const std::vector<std::string> links = page_links(read_bytes(page));
  for (const std::string& l : links) {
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
