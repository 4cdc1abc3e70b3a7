// Typed reads from a toml++ tree with errors that name file, line and column (toml++'s source
// regions), and the unknown-key check with its "did you mean". Shared by the sequence parser and
// the rig configuration parser.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "sequences/source_pos.hpp"

// Debian's toml++ 3.3 is a compiled shared library built with exceptions: its functions live in
// the ABI namespace toml::v3::ex, and a translation unit compiled without exceptions would look
// for toml::v3::noex, which the library does not have. The parsers rely on toml::parse throwing
// toml::parse_error, so refuse such a build here with a message instead of a link error.
#if !TOML_EXCEPTIONS
#error \
    "imurig's sequence parser needs toml++ with exceptions (TOML_EXCEPTIONS=1); compile with -fexceptions"
#endif

namespace imurig::seq {

/// Reads `path` whole (toml_limits.hpp: a regular file of at most kMaxTomlFileBytes); throws
/// ParseError (no line) naming the path when it cannot be read or breaks a limit.
std::string read_text_file(const std::filesystem::path& path);

/// toml::parse with its parse_error turned into a ParseError at the error's line and column;
/// the size and nesting limits (toml_limits.hpp) are checked first.
toml::table parse_toml(std::string_view text, const std::string& file);

class TomlReader {
 public:
  explicit TomlReader(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }

  static SourcePos pos(const toml::source_region& region);
  static SourcePos pos(const toml::node& node) { return pos(node.source()); }
  static std::string_view type_name(const toml::node& node);

  [[noreturn]] void fail(SourcePos pos, std::string message) const;
  [[noreturn]] void fail(const toml::node& node, std::string message) const {
    fail(pos(node), std::move(message));
  }

  /// Throws at the first key of `table` that is not in `known`: "unknown key 'x' in <what>
  /// (did you mean 'y'?)", placed at the key.
  void check_keys(const toml::table& table, std::span<const std::string_view> known,
                  std::string_view what) const;

  // Each throws "<what> must be <type>, not <actual type>" at the value. `what` names the value,
  // e.g. "'rate_dps' of run 'run1'".
  double number(const toml::node& node, std::string_view what) const;  // integer or float
  std::int64_t integer(const toml::node& node, std::string_view what) const;
  std::string string(const toml::node& node, std::string_view what) const;
  bool boolean(const toml::node& node, std::string_view what) const;
  const toml::table& table(const toml::node& node, std::string_view what) const;
  const toml::array& array(const toml::node& node, std::string_view what) const;

 private:
  std::string file_;
};

}  // namespace imurig::seq
