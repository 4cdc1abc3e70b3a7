#include "rig/common/wire_trace.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <string>

#include <fmt/chrono.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "rig/common/log.hpp"

namespace imurig::trace {

namespace {

struct TraceFile {
  std::mutex mutex;
  std::ofstream out;
  std::atomic<bool> open{false};
  std::atomic<std::uint64_t> written{0};

  ~TraceFile() {
    if (out.is_open()) out.flush();
  }
};

TraceFile& trace_file() {
  static TraceFile file;
  return file;
}

std::string hex_of(std::span<const std::uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(bytes.size() * 2);
  for (std::uint8_t b : bytes) {
    out += kDigits[b >> 4];
    out += kDigits[b & 0xF];
  }
  return out;
}

std::string wall_now_utc() {
  const auto now = std::chrono::system_clock::now();
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  return fmt::format("{:%Y-%m-%dT%H:%M:%S}.{:03d}Z",
                     fmt::gmtime(std::chrono::system_clock::to_time_t(now)), static_cast<int>(ms));
}

}  // namespace

void open(const std::filesystem::path& path) {
  TraceFile& f = trace_file();
  std::lock_guard lock(f.mutex);
  if (f.out.is_open()) f.out.close();
  f.out.open(path, std::ios::out | std::ios::trunc);
  if (!f.out) {
    f.open = false;
    throw std::runtime_error("--trace " + path.string() + ": cannot open the file for writing");
  }
  f.open = true;
}

void close() {
  TraceFile& f = trace_file();
  std::lock_guard lock(f.mutex);
  f.open = false;
  if (f.out.is_open()) f.out.close();
}

bool active() {
  return trace_file().open.load(std::memory_order_relaxed) || log::enabled(log::Level::kTrace);
}

std::uint64_t records_written() {
  return trace_file().written.load();
}

void record(const WireRecord& r) {
  if (!active()) return;
  const char* dir = r.direction == Direction::kTx ? "tx" : "rx";
  if (log::enabled(log::Level::kTrace)) {
    log::trace("{} {} {} {}", r.device, dir, r.type, r.text.empty() ? hex_of(r.raw) : r.text);
  }
  TraceFile& f = trace_file();
  if (!f.open.load(std::memory_order_relaxed)) return;
  nlohmann::json j = {{"t_rig_s", r.t_rig_s}, {"wall", wall_now_utc()},
                      {"device", r.device},   {"port", r.port},
                      {"dir", dir},           {"type", r.type}};
  if (!r.text.empty()) j["text"] = r.text;
  j["hex"] = hex_of(r.raw);
  std::lock_guard lock(f.mutex);
  f.out << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  f.out.flush();  // a trace is read when something went wrong: keep it on disk as it grows
  f.written.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace imurig::trace
