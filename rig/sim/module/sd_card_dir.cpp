#include "rig/sim/module/sd_card_dir.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <stdexcept>
#include <string>
#include <system_error>

#include "rig/io/owned_dir.hpp"

namespace imurig::sim {
namespace {

constexpr std::string_view kSdMarkerLine = "imurig simulated SD card";

bool card_entry(const std::filesystem::directory_entry& e) {
  std::error_code ec;
  return e.is_regular_file(ec) && !e.is_symlink(ec) &&
         is_card_file_name(e.path().filename().string());
}

std::invalid_argument sd_error(std::string_view option, const std::filesystem::path& dir,
                               const std::string& what) {
  return std::invalid_argument(io::path_error(option, dir, what));
}

}  // namespace

bool is_card_file_name(std::string_view name) {
  if (name.size() != 12 || name[0] != 'R' || name[8] != '.') return false;
  for (std::size_t i = 1; i <= 7; ++i) {
    if (name[i] < '0' || name[i] > '9') return false;
  }
  const std::string_view ext = name.substr(9);
  return ext == "IMR" || ext == "INF";
}

SdCardClaim claim_sd_card_dir(const std::filesystem::path& dir, std::string_view option) {
  if (dir.empty()) throw std::invalid_argument(std::string(option) + ": needs a directory");
  std::error_code ec;
  const auto st = std::filesystem::status(dir, ec);
  if (!std::filesystem::exists(st)) {
    std::filesystem::create_directories(dir, ec);
    if (ec) throw sd_error(option, dir, "cannot create the simulated SD card: " + ec.message());
    io::write_dir_marker(dir, kSdCardMarker, kSdMarkerLine);
    return SdCardClaim::kCreated;
  }
  if (!std::filesystem::is_directory(st)) {
    throw sd_error(option, dir,
                   "exists and is not a directory; the simulated SD card needs a directory of "
                   "its own (new, empty, or one rig made a card before)");
  }
  if (io::has_dir_marker(dir, kSdCardMarker, kSdMarkerLine)) return SdCardClaim::kMarked;
  const auto foreign = io::first_foreign_entry(dir, card_entry, option);
  if (foreign) {
    throw sd_error(option, dir,
                   "not a simulated SD card: it holds " + foreign->filename().string() +
                       ", which is not a card file; rig uses only a new or empty directory, or "
                       "one it made a card before (marker " +
                       std::string(kSdCardMarker) + "), and leaves this one untouched");
  }
  const bool empty = !io::first_foreign_entry(
      dir, [](const std::filesystem::directory_entry&) { return false; }, option);
  io::write_dir_marker(dir, kSdCardMarker, kSdMarkerLine);
  return empty ? SdCardClaim::kEmpty : SdCardClaim::kAdopted;
}

std::size_t clear_sd_card(const std::filesystem::path& dir) {
  std::size_t removed = 0;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!card_entry(*it)) continue;
    std::error_code rm;
    if (std::filesystem::remove(it->path(), rm)) ++removed;
  }
  return removed;
}

std::filesystem::path default_sd_card_dir(std::string_view stem) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    (std::string(stem) + "-" + std::to_string(::geteuid()));
  struct stat st {};
  if (::lstat(dir.c_str(), &st) != 0) {
    ::mkdir(dir.c_str(), 0700);  // private to the user; a failure is reported by the claim
    return dir;
  }
  {
    if (S_ISLNK(st.st_mode) || !S_ISDIR(st.st_mode) || st.st_uid != ::geteuid()) {
      throw std::invalid_argument(
          dir.string() +
          ": the default simulated SD card is a symbolic link, not a directory, or not yours; "
          "give a directory with --sd-dir / --sim-dir");
    }
  }
  return dir;
}

}  // namespace imurig::sim
