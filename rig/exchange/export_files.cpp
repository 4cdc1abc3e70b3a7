#include "rig/exchange/export_files.hpp"

#include <stdexcept>
#include <system_error>

#include "db/sha256.hpp"
#include "rig/io/text_file.hpp"

namespace imurig::exchange {

void prepare_output_dir(const std::filesystem::path& dir, bool force) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec)) {
    if (!std::filesystem::is_directory(dir, ec)) {
      throw std::runtime_error("--out " + dir.string() + ": exists and is not a directory");
    }
    if (!std::filesystem::is_empty(dir, ec) && !force) {
      throw std::runtime_error("--out " + dir.string() +
                               ": directory is not empty (use --force to overwrite)");
    }
    return;
  }
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("--out " + dir.string() + ": cannot create: " + ec.message());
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
