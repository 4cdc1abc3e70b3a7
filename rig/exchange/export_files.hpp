// Files an export writes and how the manifest describes them: name, size, SHA-256 (lowercase
// hex, as `sha256sum` prints it) and, for CSV files, the number of data rows (header and
// comment lines not counted). Also the output-directory rule of every `rig export`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace imurig::exchange {

struct ExportedFile {
  std::string name;  // relative to the export directory, '/' separated
  std::uint64_t bytes = 0;
  std::string sha256;
  std::optional<std::uint64_t> rows;  // CSV data rows
};

/// The marker of an export directory: its first line "imurig export", then the name (relative,
/// '/' separated) of every file rig export wrote there.
inline constexpr std::string_view kExportMarker = ".imurig-export";

/// Creates `dir` (and parents) and marks it (kExportMarker). Throws std::runtime_error naming it
/// when it exists and is not an empty directory, unless `force`: then only files an earlier
/// export wrote (listed in the marker) are replaced; any other file is never overwritten.
void prepare_output_dir(const std::filesystem::path& dir, bool force);

/// Writes `content` to dir/name (atomically, io::write_text_file) and describes it. In a marked
/// export directory (at or a few levels above dir) an existing file the export did not write is
/// refused (std::runtime_error naming it) and the name is recorded in the marker before writing.
/// `csv`: count data rows (non-blank lines that are not '#' comments, minus the header).
ExportedFile write_export_file(const std::filesystem::path& dir, const std::string& name,
                               std::string_view content, bool csv);

/// {"name", "bytes", "sha256", "rows"(CSV only)}.
nlohmann::json to_json(const ExportedFile& file);

/// Data rows of CSV text (as write_export_file counts them).
std::uint64_t csv_data_rows(std::string_view text);

/// Lowercase SHA-256 hex of bytes.
std::string sha256_hex_bytes(std::span<const std::uint8_t> bytes);

}  // namespace imurig::exchange
