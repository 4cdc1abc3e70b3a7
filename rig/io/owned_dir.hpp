// Directories rig writes into, and the marker files that say rig owns them (docs/robustness.md,
// "Data safety"). rig never removes or overwrites a file it did not create:
//  - an output directory (`rig report --out`, `rig allan --out`, `rig calibrate --out`,
//    `rig simulate --samples-csv`) is used only when it is missing, empty, or carries the marker
//    kOutputDirMarker that rig left there when it claimed the directory before;
//  - everything else is an error naming the option and the path, before anything is written.
// The simulated SD card has its own marker (rig/sim/module/sd_card_dir.hpp) and `rig export` a
// marker that lists every file it wrote (rig/exchange/export_files.hpp).
#pragma once

#include <algorithm>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace imurig::io {

inline constexpr std::string_view kOutputDirMarker = ".imurig-output";

/// Whether `dir` holds a regular file `marker` whose first line is `first_line`.
bool has_dir_marker(const std::filesystem::path& dir, std::string_view marker,
                    std::string_view first_line);

/// Writes dir/marker holding `first_line` and a note for the user (atomically).
void write_dir_marker(const std::filesystem::path& dir, std::string_view marker,
                      std::string_view first_line);

/// Claims `dir` for a command's output files (see the file comment); `option` names the option
/// in errors ("--out"). Throws std::runtime_error naming option, path and reason.
void claim_output_dir(const std::filesystem::path& dir, std::string_view option);

/// "<option> <path>: <what>" for error messages.
std::string path_error(std::string_view option, const std::filesystem::path& path,
                       std::string_view what);

/// The first entry of `dir` (in name order) for which `ours(entry)` is false, or nullopt. Throws
/// std::runtime_error naming `option` and the path when the directory cannot be listed.
template <class Pred>
std::optional<std::filesystem::path> first_foreign_entry(const std::filesystem::path& dir,
                                                         Pred ours, std::string_view option) {
  std::error_code ec;
  std::vector<std::filesystem::path> foreign;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!ours(*it)) foreign.push_back(it->path());
  }
  if (ec) throw std::runtime_error(path_error(option, dir, "cannot list: " + ec.message()));
  if (foreign.empty()) return std::nullopt;
  return *std::min_element(foreign.begin(), foreign.end());
}

}  // namespace imurig::io
