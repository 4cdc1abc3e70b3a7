#include "rig/exchange/export_files.hpp"

#include <fstream>
#include <optional>
#include <set>
#include <stdexcept>
#include <system_error>

#include "db/sha256.hpp"
#include "rig/io/owned_dir.hpp"
#include "rig/io/text_file.hpp"

namespace imurig::exchange {
namespace {

constexpr std::string_view kExportMarkerLine = "imurig export";
constexpr int kExportMarkerLevels = 4;  // run dir, its subfolders, a campaign's run dirs

// The directory of the nearest export marker at or above `dir` (a few levels), if any.
std::optional<std::filesystem::path> export_root(std::filesystem::path dir) {
  for (int level = 0; level < kExportMarkerLevels && !dir.empty(); ++level) {
    if (io::has_dir_marker(dir, kExportMarker, kExportMarkerLine)) return dir;
    if (dir == dir.parent_path()) break;
    dir = dir.parent_path();
  }
  return std::nullopt;
}

std::set<std::string> exported_names(const std::filesystem::path& root) {
  std::set<std::string> names;
  std::ifstream in(root / std::string(kExportMarker), std::ios::binary);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') names.insert(line);
  }
  return names;
}

// Refuses to replace a file the export did not write; records the name it is about to write.
void claim_export_file(const std::filesystem::path& path) {
  const auto root = export_root(path.parent_path());
  if (!root) return;  // not a `rig export` directory (library use): nothing to check
  const std::string rel = path.lexically_relative(*root).generic_string();
  const std::set<std::string> names = exported_names(*root);
  if (names.count(rel) != 0) return;
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::symlink_status(path, ec))) {
    throw std::runtime_error("--out " + root->string() + ": " + rel +
                             " exists and was not written by rig export; it is left as it is and "
                             "the export stops (move it away or export elsewhere)");
  }
  std::ofstream out(*root / std::string(kExportMarker), std::ios::binary | std::ios::app);
  out << rel << '\n';
  if (!out)
    throw std::runtime_error(root->string() + ": cannot update " + std::string(kExportMarker));
}

}  // namespace

void prepare_output_dir(const std::filesystem::path& dir, bool force) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec)) {
    if (!std::filesystem::is_directory(dir, ec)) {
      throw std::runtime_error("--out " + dir.string() + ": exists and is not a directory");
    }
    if (!std::filesystem::is_empty(dir, ec) && !force) {
      throw std::runtime_error("--out " + dir.string() +
                               ": directory is not empty (use --force to write into it: files of "
                               "an earlier export are replaced, nothing else)");
    }
  } else {
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("--out " + dir.string() + ": cannot create: " + ec.message());
  }
  if (!io::has_dir_marker(dir, kExportMarker, kExportMarkerLine)) {
    io::write_dir_marker(dir, kExportMarker, kExportMarkerLine);
  }
}

std::uint64_t csv_data_rows(std::string_view text) {
  std::uint64_t lines = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(pos, nl - pos);
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
    if (!line.empty() && line.front() != '#') ++lines;
    pos = nl + 1;
  }
  return lines == 0 ? 0 : lines - 1;
}

std::string sha256_hex_bytes(std::span<const std::uint8_t> bytes) {
  db::Sha256 h;
  h.update(bytes);
  const db::Sha256Digest d = h.finish();
  return db::to_hex(d);
}

ExportedFile write_export_file(const std::filesystem::path& dir, const std::string& name,
                               std::string_view content, bool csv) {
  const std::filesystem::path path = dir / name;
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  claim_export_file(path);
  io::write_text_file(path, std::string(content));
  ExportedFile f;
  f.name = name;
  f.bytes = content.size();
  f.sha256 = db::sha256_hex(content);
  if (csv) f.rows = csv_data_rows(content);
  return f;
}

nlohmann::json to_json(const ExportedFile& file) {
  nlohmann::json j = {{"name", file.name}, {"bytes", file.bytes}, {"sha256", file.sha256}};
  if (file.rows) j["rows"] = *file.rows;
  return j;
}

}  // namespace imurig::exchange
