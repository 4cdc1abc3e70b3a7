#include "rig/devices/module/download.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

#include "firmware-protocol/crc32c.hpp"

namespace imurig::rig::module {
namespace {

constexpr std::uint32_t kUnit = DownloadState::kUnit;

std::size_t unit_count(std::uint32_t size) {
  return (size + kUnit - 1) / kUnit;
}

struct Range {
  std::uint32_t first_unit = 0;
  std::uint32_t end_unit = 0;  // exclusive
  std::uint16_t block_size = 0;
  std::uint32_t bytes_got = 0;
  RigClock::time_point last_activity;
};

void write_all_fd(int fd, const std::uint8_t* data, std::size_t size, const std::string& path) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0)
      throw std::runtime_error(fmt::format("{}: write failed: {}", path, std::strerror(errno)));
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

// Writes `bytes` to `path` durably: temp file, fsync, rename, fsync of the directory.
// The temporary file is a fresh one (O_EXCL: "path.tmp", "path.tmp1", ...): a file of the user's
// that happens to have such a name is never truncated.
void write_file_durably(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  std::string tmp;
  int fd = -1;
  for (int i = 0; i < 1000 && fd < 0; ++i) {
    tmp = path.string() + ".tmp" + (i == 0 ? std::string() : std::to_string(i));
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0)
    throw std::runtime_error(fmt::format("{}: cannot create: {}", tmp, std::strerror(errno)));
  write_all_fd(fd, bytes.data(), bytes.size(), tmp);
  if (::fsync(fd) != 0) {
    ::close(fd);
    throw std::runtime_error(fmt::format("{}: fsync failed: {}", tmp, std::strerror(errno)));
  }
  ::close(fd);
  std::filesystem::rename(tmp, path);
  const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

std::filesystem::path part_path(const std::filesystem::path& out) {
  return out.string() + ".part";
}
std::filesystem::path map_path(const std::filesystem::path& out) {
  return out.string() + ".part.map";
}

// Whether out.part / out.part.map are a partial download of rig's (or absent): only then may they
// be written or removed — a file of the user's of such a name is left alone.
bool partial_files_are_ours(const std::filesystem::path& out) {
  std::error_code ec;
  const bool part = std::filesystem::exists(std::filesystem::symlink_status(part_path(out), ec));
  const bool map = std::filesystem::exists(std::filesystem::symlink_status(map_path(out), ec));
  if (!part && !map) return true;
  std::ifstream in(map_path(out));
  std::string magic;
  return map && static_cast<bool>(in >> magic) && magic == "imurig-part";
}

void remove_partial(const std::filesystem::path& out) {
  std::error_code ignore;
  std::filesystem::remove(part_path(out), ignore);
  std::filesystem::remove(map_path(out), ignore);
}

}  // namespace

void DownloadState::reset(const fw::RecordingInfo& info) {
  name = std::string(info.name.view());
  size = info.size_bytes;
  crc32c = info.crc32c;
  data.assign(size, 0);
  have.assign(unit_count(size), 0);
}

bool DownloadState::matches(const fw::RecordingInfo& info) const {
  return name == info.name.view() && size == info.size_bytes && crc32c == info.crc32c &&
         data.size() == size && have.size() == unit_count(size);
}

bool DownloadState::complete() const {
  return std::all_of(have.begin(), have.end(), [](std::uint8_t h) { return h != 0; });
}

std::uint64_t DownloadState::bytes_present() const {
  std::uint64_t n = 0;
  for (std::size_t u = 0; u < have.size(); ++u) {
    if (have[u]) n += std::min<std::uint64_t>(kUnit, size - u * kUnit);
  }
  return n;
}

Result<DownloadReport> fetch_recording(ModuleClient& client, const fw::RecordingInfo& info,
                                       DownloadState& state, const DownloadOptions& options) {
  if (info.flags & fw::kRecordingActive) {
    return ClientError{ClientError::Kind::kRefused, fw::ErrorCode::kRecordingInProgress,
                       fmt::format("{}: recording '{}' is still being written; stop it first",
                                   client.port(), info.name.view())};
  }
  if (!state.matches(info)) state.reset(info);
  EventLoop& loop = client.loop();
  DownloadReport report;
  report.size = info.size_bytes;
  report.crc32c = info.crc32c;
  report.bytes_resumed = state.bytes_present();
  const auto started = RigClock::now();

  std::uint16_t block_size = options.block_size;
  if (block_size == 0) {
    auto id = client.identify();
    if (!id) return id.error();
    block_size = id.value().max_block_size;
  }
  block_size = static_cast<std::uint16_t>(
      std::max<std::uint32_t>(options.min_block_size, block_size / kUnit * kUnit));

  std::map<std::uint16_t, Range> in_flight;
  // Every range this download asked for, by request id: a block is taken only if it answers one
  // of them and lies inside it (a block of another host session's request is not this file's).
  std::map<std::uint16_t, Range> asked;
  std::optional<ClientError> failure;
  bool activity = false;
  std::uint64_t ranges_finished = 0;  // ranges completed by their blocks (not expired ones)
  std::uint64_t ranges_refused = 0;   // answered kBusy: requested again
  int window = options.window;        // shrinks when the module says it has no room for more
  // The idle timeout adapts to the line: the module batches frames into large writes, and on a
  // slow line (115200 baud: 0.36 s per 4 KiB block) a batch takes longer than the default
  // timeout. Three times the longest gap seen between blocks, capped at ten times the option;
  // before the first block, four times the option (the first batch is on its way).
  auto last_block_at = RigClock::time_point::min();
  RigClock::duration longest_gap{0};
  auto idle_timeout = [&] {
    if (last_block_at == RigClock::time_point::min()) return 4 * options.idle_timeout;
    return std::clamp<RigClock::duration>(3 * longest_gap, options.idle_timeout,
                                          10 * options.idle_timeout);
  };
  std::uint64_t present = report.bytes_resumed;
  auto last_progress = started - std::chrono::hours(1);  // not min(): now - min() overflows
  std::uint64_t last_progress_bytes = 0;

  // At most every 100 ms of rig time or every 1 % of the file, whichever comes first (a fast
  // link moves much more than 1 % in 100 ms).
  auto report_progress = [&](bool force) {
    if (!options.progress) return;
    const auto now = RigClock::now();
    if (!force && now - last_progress < 100ms &&
        (present - last_progress_bytes) * 100 < state.size) {
      return;
    }
    last_progress = now;
    last_progress_bytes = present;
    const double elapsed = std::chrono::duration<double>(now - started).count();
    DownloadProgress p;
    p.bytes_received = present;
    p.total_bytes = state.size;
    p.rate_bytes_per_s =
        elapsed > 0 ? static_cast<double>(present - report.bytes_resumed) / elapsed : 0.0;
    p.eta_s = p.rate_bytes_per_s > 0
                  ? static_cast<double>(state.size - present) / p.rate_bytes_per_s
                  : 0.0;
    options.progress(p);
  };

  client.set_block_handlers(
      [&](std::uint16_t id, const fw::ReadBlockResponse& block) {
        ++report.blocks;
        activity = true;
        const auto arrived = RigClock::now();
        if (last_block_at != RigClock::time_point::min()) {
          longest_gap = std::max(longest_gap, arrived - last_block_at);
        }
        last_block_at = arrived;
        const std::uint64_t end = std::uint64_t{block.offset} + block.data.size();
        if (block.file_size != state.size || end > state.size) return;  // not this file
        const auto asked_it = asked.find(id);
        if (asked_it == asked.end() || block.offset < asked_it->second.first_unit * kUnit ||
            end > std::uint64_t{asked_it->second.end_unit} * kUnit) {
          ++report.foreign_blocks;
          return;  // answers nothing this download asked for
        }
        std::copy(block.data.begin(), block.data.end(),
                  state.data.begin() + static_cast<std::ptrdiff_t>(block.offset));
        // Mark every unit the block covers completely (the file's last unit may be short).
        for (std::uint64_t u = (block.offset + kUnit - 1) / kUnit; u * kUnit < end; ++u) {
          const std::uint64_t unit_end = std::min<std::uint64_t>((u + 1) * kUnit, state.size);
          if (unit_end > end) break;
          if (!state.have[u]) {
            state.have[u] = 1;
            present += unit_end - u * kUnit;
          }
        }
        // The module serves ranges one after the other: while any block arrives, a range still
        // queued behind it (nothing received yet) is waiting, not lost, so its idle clock
        // restarts. Otherwise a slow line (a 64 KiB range takes 5.7 s at 115200 baud) would
        // expire the queued range, re-request it and halve the block size for nothing.
        for (auto& [queued_id, queued] : in_flight) {
          if (queued.bytes_got == 0) queued.last_activity = RigClock::now();
        }
        auto it = in_flight.find(id);
        if (it == in_flight.end()) return;  // a late block of an expired range: kept anyway
        it->second.bytes_got += static_cast<std::uint32_t>(block.data.size());
        it->second.last_activity = RigClock::now();
        const bool short_block = block.data.size() < it->second.block_size;
        const bool range_done = std::all_of(state.have.begin() + it->second.first_unit,
                                            state.have.begin() + it->second.end_unit,
                                            [](std::uint8_t h) { return h != 0; });
        if (short_block || range_done) {
          in_flight.erase(it);
          ++ranges_finished;
        }
        report_progress(false);
      },
      [&](std::uint16_t id, const fw::ErrorResponse& error) {
        if (!in_flight.count(id)) return;
        if (error.code == fw::ErrorCode::kBusy) {  // "not now": its holes are requested again
          in_flight.erase(id);
          ++ranges_refused;
          window = std::max(1, static_cast<int>(in_flight.size()));
          return;
        }
        failure = ClientError{ClientError::Kind::kModule, error.code,
                              fmt::format("{}: reading '{}' refused: {}", client.port(),
                                          info.name.view(), fw::to_string(error.code))};
      });

  // The next hole not already requested, as a range of at most one request's blocks.
  auto next_hole = [&](std::uint32_t max_units) -> std::optional<Range> {
    const std::uint32_t units = static_cast<std::uint32_t>(state.have.size());
    auto requested = [&](std::uint32_t u) {
      for (const auto& [id, r] : in_flight) {
        if (u >= r.first_unit && u < r.end_unit) return true;
      }
      return false;
    };
    for (std::uint32_t u = 0; u < units; ++u) {
      if (state.have[u] || requested(u)) continue;
      Range r;
      r.first_unit = u;
      r.end_unit = u;
      while (r.end_unit < units && r.end_unit - u < max_units && !state.have[r.end_unit] &&
             !requested(r.end_unit)) {
        ++r.end_unit;
      }
      return r;
    }
    return std::nullopt;
  };

  int idle_rounds = 0;
  while (!state.complete() && !failure) {
    const std::uint32_t max_units = block_size / kUnit * options.blocks_per_request;
    while (static_cast<int>(in_flight.size()) < window) {
      auto hole = next_hole(max_units);
      if (!hole) break;
      fw::ReadBlockRequest request;
      request.name = info.name;
      request.offset = hole->first_unit * kUnit;
      request.length = std::min<std::uint32_t>(hole->end_unit * kUnit, state.size) - request.offset;
      request.block_size = block_size;
      hole->block_size = block_size;
      hole->last_activity = RigClock::now();
      const std::uint16_t id = client.send_read_block(request);
      ++report.requests;
      in_flight[id] = *hole;
      asked[id] = *hole;
    }
    if (in_flight.empty()) break;
    auto earliest_idle = RigClock::time_point::max();
    for (const auto& [id, r] : in_flight) {
      earliest_idle = std::min(earliest_idle, r.last_activity + idle_timeout());
    }
    activity = false;
    const std::uint64_t finished_before = ranges_finished;
    const std::uint64_t refused_before = ranges_refused;
    loop.run_until(
        [&] {
          return ranges_finished > finished_before || ranges_refused > refused_before ||
                 failure.has_value();
        },
        earliest_idle);
    // Ranges that went quiet: forget them; their holes are requested again.
    const auto now = RigClock::now();
    bool lossy = false;
    for (auto it = in_flight.begin(); it != in_flight.end();) {
      if (it->second.last_activity + idle_timeout() <= now) {
        const std::uint32_t wanted = (it->second.end_unit - it->second.first_unit) * kUnit;
        if (it->second.bytes_got < wanted / 2) lossy = true;
        it = in_flight.erase(it);
      } else {
        ++it;
      }
    }
    if (lossy && block_size / 2 >= options.min_block_size) {
      block_size = static_cast<std::uint16_t>(block_size / 2 / kUnit * kUnit);
    }
    // Only data counts as progress: ranges dropped above for going quiet do not.
    idle_rounds = activity || ranges_finished > finished_before || ranges_refused > refused_before
                      ? 0
                      : idle_rounds + 1;
    if (idle_rounds > options.max_idle_rounds) {
      failure =
          ClientError{client.link_failed() ? ClientError::Kind::kLink : ClientError::Kind::kTimeout,
                      fw::ErrorCode::kNone,
                      fmt::format("{}: download of '{}' stalled at {} of {} bytes (resumable)",
                                  client.port(), info.name.view(), present, state.size)};
    }
  }
  client.set_block_handlers(nullptr, nullptr);
  report.final_block_size = block_size;
  report.seconds = std::chrono::duration<double>(RigClock::now() - started).count();
  report_progress(true);
  if (failure) return *failure;
  // PROTOCOL.md §5 step 5: the file check value. Per-block CRC-32s cannot catch a file assembled
  // from valid blocks of another recording; CRC-32C over the whole file does.
  const std::uint32_t crc = fw::crc32c(state.data);
  if (crc != info.crc32c) {
    // Every byte arrived but the file is not the one listed: start afresh next time.
    state.have.assign(state.have.size(), 0);
    return ClientError{
        ClientError::Kind::kVerification, fw::ErrorCode::kNone,
        fmt::format("{}: recording '{}' ({} bytes): CRC-32C of the downloaded bytes is {:08x}, "
                    "the module lists {:08x}; not stored, downloaded afresh next time",
                    client.port(), info.name.view(), state.size, crc, info.crc32c)};
  }
  return report;
}

void save_partial(const DownloadState& state, const std::filesystem::path& out) {
  write_file_durably(part_path(out), state.data);
  // Map: "imurig-part 2" name size crc32c unit (version 2: the listing's CRC-32C), then one '0'/'1'
  // per unit.
  std::string map = fmt::format("imurig-part 2 {} {} {} {}\n", state.name, state.size, state.crc32c,
                                DownloadState::kUnit);
  for (std::uint8_t h : state.have) map.push_back(h ? '1' : '0');
  map.push_back('\n');
  write_file_durably(map_path(out),
                     std::span(reinterpret_cast<const std::uint8_t*>(map.data()), map.size()));
}

bool load_partial(const std::filesystem::path& out, const fw::RecordingInfo& info,
                  DownloadState& state) {
  std::ifstream map(map_path(out));
  std::ifstream part(part_path(out), std::ios::binary);
  if (!map || !part) return false;
  std::string magic, version, name, bits;
  std::uint32_t size = 0, crc = 0, unit = 0;
  if (!(map >> magic >> version >> name >> size >> crc >> unit >> bits)) return false;
  if (magic != "imurig-part" || version != "2" || unit != DownloadState::kUnit) return false;
  if (name != info.name.view() || size != info.size_bytes || crc != info.crc32c) return false;
  if (bits.size() != unit_count(size)) return false;
  std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(part)), {});
  if (data.size() != size) return false;
  state.name = name;
  state.size = size;
  state.crc32c = crc;
  state.data = std::move(data);
  state.have.resize(bits.size());
  for (std::size_t i = 0; i < bits.size(); ++i) state.have[i] = bits[i] == '1' ? 1 : 0;
  return true;
}

Result<DownloadReport> download_recording(ModuleClient& client, const std::string& name,
                                          const std::filesystem::path& out,
                                          const DownloadOptions& options) {
  auto listing = client.list_recordings();
  if (!listing) return listing.error();
  const auto& all = listing.value();
  const auto it = std::find_if(all.begin(), all.end(),
                               [&](const fw::RecordingInfo& r) { return r.name.view() == name; });
  if (it == all.end()) {
    return ClientError{
        ClientError::Kind::kModule, fw::ErrorCode::kNotFound,
        fmt::format("{}: no recording named '{}' on the module", client.port(), name)};
  }
  DownloadState state;
  if (!load_partial(out, *it, state)) state.reset(*it);
  auto result = fetch_recording(client, *it, state, options);
  const bool ours = partial_files_are_ours(out);
  if (!result) {
    if (result.error().kind == ClientError::Kind::kVerification) {
      // The bytes are not the listed file: no partial to resume from, and the error names `out`.
      if (ours) remove_partial(out);
      ClientError error = result.error();
      error.message += fmt::format("; {} not written", out.string());
      return error;
    }
    if (state.bytes_present() > 0 && ours) save_partial(state, out);
    return result;
  }
  write_file_durably(out, state.data);
  if (ours) remove_partial(out);
  return result;
}

}  // namespace imurig::rig::module
