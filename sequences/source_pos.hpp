// Where a value came from in a TOML file, and the one error type of the sequence and rig
// configuration parsers. Messages are compiler style, "file:line:col: message", so editors and
// terminals can jump to the place.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace imurig::seq {

/// 1-based line and column in a source file (toml++'s source_position); line 0 means unknown
/// (a value built in code, or the file itself could not be read).
struct SourcePos {
  std::uint32_t line = 0;
  std::uint32_t column = 0;

  bool known() const { return line != 0; }
  friend bool operator==(const SourcePos&, const SourcePos&) = default;
};

/// "file:line:col", "file" when pos is unknown, "line:col" when file is empty.
std::string format_place(std::string_view file, SourcePos pos);

/// A sequence or rig configuration file that cannot be read, is not valid TOML, or does not
/// have the expected structure (unknown key, wrong type, missing key). what() is
/// "file:line:col: message".
class ParseError : public std::runtime_error {
 public:
  ParseError(std::string file, SourcePos pos, std::string message);

  const std::string& file() const { return file_; }
  SourcePos pos() const { return pos_; }
  /// The message without the place.
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  SourcePos pos_;
  std::string message_;
};

}  // namespace imurig::seq
