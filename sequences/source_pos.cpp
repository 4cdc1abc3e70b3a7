#include "sequences/source_pos.hpp"

#include <utility>

#include <fmt/format.h>

namespace imurig::seq {

std::string format_place(std::string_view file, SourcePos pos) {
  if (!pos.known()) return std::string(file);
  if (file.empty()) return fmt::format("{}:{}", pos.line, pos.column);
  return fmt::format("{}:{}:{}", file, pos.line, pos.column);
}

ParseError::ParseError(std::string file, SourcePos pos, std::string message)
    : std::runtime_error(format_place(file, pos) + ": " + message),
      file_(std::move(file)),
      pos_(pos),
      message_(std::move(message)) {}

}  // namespace imurig::seq
