#include "rig/io/owned_dir.hpp"

#include <fstream>

#include "rig/io/text_file.hpp"

namespace imurig::io {

std::string path_error(std::string_view option, const std::filesystem::path& path,
                       std::string_view what) {
  std::string out;
  if (!option.empty()) out += std::string(option) + ' ';
  out += path.string() + ": " + std::string(what);
  return out;
}

bool has_dir_marker(const std::filesystem::path& dir, std::string_view marker,
                    std::string_view first_line) {
  const std::filesystem::path p = dir / std::string(marker);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(std::filesystem::symlink_status(p, ec))) return false;
  std::ifstream in(p, std::ios::binary);
  std::string line;
  return static_cast<bool>(std::getline(in, line)) && line == first_line;
}

void write_dir_marker(const std::filesystem::path& dir, std::string_view marker,
                      std::string_view first_line) {
  write_text_file(dir / std::string(marker),
                  std::string(first_line) +
                      "\n# Written by rig (docs/robustness.md): rig removes or overwrites only "
                      "what it wrote here.\n");
}

void claim_output_dir(const std::filesystem::path& dir, std::string_view option) {
  constexpr std::string_view kFirstLine = "imurig output directory";
  std::error_code ec;
  const auto st = std::filesystem::status(dir, ec);
  if (std::filesystem::exists(st)) {
    if (!std::filesystem::is_directory(st)) {
      throw std::runtime_error(path_error(option, dir, "exists and is not a directory"));
    }
    if (has_dir_marker(dir, kOutputDirMarker, kFirstLine)) return;
    const auto foreign = first_foreign_entry(
        dir, [](const std::filesystem::directory_entry&) { return false; }, option);
    if (foreign) {
      throw std::runtime_error(path_error(
          option, dir,
          "the directory is not empty and rig did not create it (it holds " +
              foreign->filename().string() +
              "); rig writes only into a new or empty directory, or one it wrote before"));
    }
  } else {
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error(path_error(option, dir, "cannot create: " + ec.message()));
  }
  write_dir_marker(dir, kOutputDirMarker, kFirstLine);
}

}  // namespace imurig::io
