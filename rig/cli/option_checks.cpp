#include "rig/cli/option_checks.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include <fmt/format.h>

#include "rig/campaign/sim_session.hpp"

namespace imurig::cli {
namespace {

std::optional<double> parse_double_option(const std::string& text) {
  if (text.empty()) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

std::optional<long long> parse_count_option(const std::string& text) {
  long long v = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) {
    return std::nullopt;
  }
  const auto [p, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || p != last) return std::nullopt;
  return v;
}

}  // namespace

CLI::Validator finite_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const auto v = parse_double_option(text);
        if (v && std::isfinite(*v) && *v >= lo && *v <= hi) return {};
        return fmt::format("'{}' is not a number from {:g} to {:g}", text, lo, hi);
      },
      fmt::format("NUMBER in [{:g}, {:g}]", lo, hi));
}

CLI::Validator time_scale_check(bool allow_virtual) {
  const double lo = campaign::kMinTimeScale;
  const double hi = campaign::kMaxTimeScale;
  return CLI::Validator(
      [allow_virtual, lo, hi](std::string& text) -> std::string {
        const auto v = parse_double_option(text);
        if (v && allow_virtual && *v == 0.0) return {};
        if (v && std::isfinite(*v) && *v >= lo && *v <= hi) return {};
        return fmt::format("'{}' is not a time scale: {}a finite number from {:g} to {:g}", text,
                           allow_virtual ? "0 (virtual time) or " : "", lo, hi);
      },
      allow_virtual ? "0 or [0.1, 1000]" : "[0.1, 1000]");
}

CLI::Validator seed_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (parse_count_option(text)) return {};
        return fmt::format("'{}' is not a seed: an integer from 0 to {}", text,
                           std::numeric_limits<std::int64_t>::max());
      },
      "INTEGER in [0, 2^63-1]");
}

CLI::Validator count_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const auto v = parse_count_option(text);
        if (v && *v >= lo && *v <= hi) return {};
        return fmt::format("'{}' is not an integer from {} to {}", text, lo, hi);
      },
      fmt::format("INTEGER in [{}, {}]", lo, hi));
}

void refuse_non_database(const std::string& path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) return;
  if (!std::filesystem::is_regular_file(st)) {
    throw std::runtime_error("--db " + path + ": exists and is not a regular file");
  }
  char head[16] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(head, sizeof head);
  const auto got = static_cast<std::size_t>(in.gcount());
  constexpr std::string_view kSqliteMagic("SQLite format 3\0", 16);
  if (got != 0 && std::string_view(head, got) != kSqliteMagic) {
    throw std::runtime_error("--db " + path +
                             ": exists and is not an SQLite database; rig leaves it untouched");
  }
}

CLI::Option* add_format_option(CLI::App* cmd, std::string& format, const std::string& what) {
  return cmd->add_option("--format", format, what)
      ->check(CLI::IsMember({"table", "csv", "json", "jsonl"}))
      ->capture_default_str();
}

}  // namespace imurig::cli
