#include "sequences/toml_limits.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>
#include <vector>

#include "sequences/source_pos.hpp"

namespace imurig::seq {
namespace {

// One pass over the text that knows just enough TOML to find keys and brackets: strings (basic,
// literal, multi-line) and comments are skipped, a key is what precedes '=' at the start of a
// line or after '{' or ',' inside an inline table, a header is a '[' or '[[' at a line's start.
class TomlNestingScanner {
 public:
  TomlNestingScanner(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  void run() {
    while (i_ < text_.size()) step();
  }

 private:
  struct Open {
    char bracket;
    std::size_t key_segments;  // of the key whose value it is
  };

  void step() {
    const char c = text_[i_];
    if (c == '#') {
      while (i_ < text_.size() && text_[i_] != '\n') advance();
      return;
    }
    if (c == '"' || c == '\'') {
      skip_string(c);
      return;
    }
    if (c == '\n') {
      newline();
    } else if (c == '[' || c == '{') {
      open(c);
    } else if (c == ']' || c == '}') {
      close(c);
    } else if (c == '.' && (in_key_ || in_header_)) {
      ++key_segments_;
      check();
    } else if (c == '=' && in_key_) {
      in_key_ = false;
    } else if (c == ',' && !open_.empty() && open_.back().bracket == '{') {
      in_key_ = true;
      key_segments_ = 1;
    }
    advance();
  }

  void newline() {
    in_header_ = false;
    if (open_.empty()) {
      in_key_ = true;
      key_segments_ = 1;
    }
  }

  void open(char c) {
    if (c == '[' && open_.empty() && in_key_ && at_line_start()) {
      in_header_ = true;
      in_key_ = false;
      key_segments_ = 1;
      if (i_ + 1 < text_.size() && text_[i_ + 1] == '[') advance();
      check();
      return;
    }
    open_.push_back({c, key_segments_});
    outer_segments_ += key_segments_;
    in_key_ = c == '{';
    key_segments_ = c == '{' ? 1 : 0;
    check();
  }

  void close(char c) {
    if (in_header_ && c == ']') {
      in_header_ = false;
      header_segments_ = key_segments_;
      key_segments_ = 0;
      if (i_ + 1 < text_.size() && text_[i_ + 1] == ']') advance();
      return;
    }
    if (!open_.empty()) {
      outer_segments_ -= open_.back().key_segments;
      open_.pop_back();
    }
    in_key_ = false;
    key_segments_ = 0;
  }

  bool at_line_start() const {
    for (std::size_t k = i_; k > 0; --k) {
      const char p = text_[k - 1];
      if (p == '\n') return true;
      if (p != ' ' && p != '\t') return false;
    }
    return true;
  }

  void skip_string(char quote) {
    const std::string_view triple = quote == '"' ? std::string_view("\"\"\"") : "'''";
    const bool multi = text_.substr(i_, 3) == triple;
    advance(multi ? 3 : 1);
    while (i_ < text_.size()) {
      const char c = text_[i_];
      if (c == '\\' && quote == '"') {
        advance(2);
      } else if (!multi && c == '\n') {
        return;  // unterminated: toml++ reports it
      } else if (c == quote && (!multi || text_.substr(i_, 3) == triple)) {
        advance(multi ? 3 : 1);
        return;
      } else {
        advance();
      }
    }
  }

  void advance(std::size_t n = 1) {
    for (std::size_t k = 0; k < n && i_ < text_.size(); ++k) {
      if (text_[i_] == '\n') {
        ++line_;
        column_ = 1;
      } else {
        ++column_;
      }
      ++i_;
    }
  }

  void check() const {
    const std::size_t depth =
        in_header_ ? key_segments_
                   : header_segments_ + outer_segments_ + key_segments_ + open_.size();
    if (depth <= kMaxTomlNesting) return;
    throw ParseError(
        file_, SourcePos{static_cast<std::uint32_t>(line_), static_cast<std::uint32_t>(column_)},
        "nested deeper than " + std::to_string(kMaxTomlNesting) +
            " levels (table header and dotted-key segments, arrays and inline tables together); "
            "the file is not parsed");
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t i_ = 0;
  std::size_t line_ = 1;
  std::size_t column_ = 1;
  bool in_key_ = true;
  bool in_header_ = false;
  std::size_t header_segments_ = 0;  // of the current [table] header
  std::size_t outer_segments_ = 0;   // key segments of the open brackets' keys
  std::size_t key_segments_ = 1;     // of the key being read
  std::vector<Open> open_;
};

}  // namespace

void check_toml_limits(std::string_view text, const std::string& file) {
  if (text.size() > kMaxTomlFileBytes) {
    throw ParseError(file, {},
                     std::to_string(text.size()) + " bytes, more than the " +
                         std::to_string(kMaxTomlFileBytes) + " a sequence or rig file may have");
  }
  TomlNestingScanner(text, file).run();
}

std::string read_toml_file(const std::filesystem::path& path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) throw ParseError(path.string(), {}, "cannot open the file");
  if (std::filesystem::is_directory(st)) {
    throw ParseError(path.string(), {}, "is a directory, not a sequence or rig file");
  }
  if (!std::filesystem::is_regular_file(st)) {
    throw ParseError(path.string(), {},
                     "not a regular file (a device, FIFO or socket); rig reads sequence and rig "
                     "files only from regular files");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path.string(), {}, "cannot open the file");
  std::string text(kMaxTomlFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw ParseError(path.string(), {}, "cannot read the file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxTomlFileBytes) {
    throw ParseError(path.string(), {},
                     "larger than " + std::to_string(kMaxTomlFileBytes) +
                         " bytes, the most a sequence or rig file may have");
  }
  return text;
}

}  // namespace imurig::seq
