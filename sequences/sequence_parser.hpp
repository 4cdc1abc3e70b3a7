// Reads a campaign from a sequence file (TOML via toml++; the format is sequences/README.md).
// Structure errors throw ParseError at the first fault, naming file, line and column: invalid
// TOML, an unknown key (with "did you mean"), a value of the wrong type, a missing or
// contradictory key, a bad `base`. Values are range-checked by validate() (sequence_validator),
// which reports every finding at once.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "sequences/sequence.hpp"

namespace imurig::seq {

/// Parses the file at `path`; messages name it as given.
Campaign parse_campaign_file(const std::filesystem::path& path);

/// Parses `text`; `file_name` is used in messages and as Campaign::source_file.
Campaign parse_campaign_string(std::string_view text, std::string file_name = "<string>");

/// The folder of the shipped campaigns (table4.toml, simulation6.toml, allan-static.toml,
/// smoke.toml): PREFIX/share/imurig/sequences for an installed program in PREFIX/bin, else the
/// source tree's sequences/ (IMURIG_SEQUENCES_DIR at build time).
std::filesystem::path shipped_sequences_dir();

/// `arg` itself when it names an existing file; otherwise a shipped campaign by name ("table4"
/// or "table4.toml"); otherwise `arg` unchanged (opening it then reports the missing file).
std::filesystem::path resolve_campaign_path(std::string_view arg);

}  // namespace imurig::seq
