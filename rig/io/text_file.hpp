// Whole-file text I/O for the rig's small output files (CSV, JSON, YAML, gnuplot scripts).
#pragma once

#include <filesystem>
#include <string>

namespace imurig::io {

// The whole file; throws std::runtime_error naming the path and the OS reason.
std::string read_text_file(const std::filesystem::path& path);

// Writes `text` to `path` atomically: into a fresh temporary file beside it first (`path.tmp`, or
// `path.tmp1`, ... when that name is taken: an existing file is never reused), then renamed over
// `path`, so a crash or a full disk never leaves a truncated file under the final name that looks
// complete.
void write_text_file(const std::filesystem::path& path, const std::string& text);

}  // namespace imurig::io
