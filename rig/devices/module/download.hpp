// Reliable download of a recording (PROTOCOL.md §5): block ranges requested with a window in
// flight, a map of the bytes received, holes re-requested after an idle timeout, the block size
// halved while blocks keep getting lost (smaller frames survive a noisy line), the file check value
// (CRC-32C of the whole file, PROTOCOL.md §3.10) verified against the listing. The module keeps no
// per-download state, so a download resumes after a reconnect (or a restart of the program, through
// the .part file and its map) by fetching only what is missing.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "rig/devices/module/module_client.hpp"

namespace imurig::rig::module {

struct DownloadProgress {
  std::uint64_t bytes_received = 0;  // distinct file bytes so far
  std::uint64_t total_bytes = 0;
  double rate_bytes_per_s = 0.0;  // over this attempt, rig time
  double eta_s = 0.0;
};

struct DownloadOptions {
  std::uint16_t block_size = 0;  // first block size; 0: the module's max_block_size
  std::uint16_t min_block_size = 256;
  std::uint32_t blocks_per_request = 16;
  int window = 2;  // ranges in flight (two keep the line busy, PROTOCOL.md §5)
  RigClock::duration idle_timeout = 500ms;
  int max_idle_rounds = 10;  // consecutive idle timeouts without any data → give up (resumable)
  std::function<void(const DownloadProgress&)> progress;
};

// The bytes of one recording as far as they have arrived; persisted beside a partial file.
struct DownloadState {
  static constexpr std::uint32_t kUnit = 256;  // bitmap granularity = the smallest block size
  std::string name;
  std::uint32_t size = 0;
  std::uint32_t crc32c = 0;  // the listing's file check value
  std::vector<std::uint8_t> data;
  std::vector<std::uint8_t> have;  // one flag per kUnit bytes

  void reset(const fw::RecordingInfo& info);
  bool matches(const fw::RecordingInfo& info) const;
  bool complete() const;
  std::uint64_t bytes_present() const;
};

struct DownloadReport {
  std::uint32_t size = 0;
  std::uint32_t crc32c = 0;          // the file check value the bytes were verified against
  std::uint64_t requests = 0;        // ReadBlock requests sent in this attempt
  std::uint64_t blocks = 0;          // blocks received (duplicates included)
  std::uint64_t foreign_blocks = 0;  // blocks answering no range of this download (ignored)
  std::uint64_t bytes_resumed = 0;   // bytes that were already present when this attempt began
  std::uint16_t final_block_size = 0;
  double seconds = 0.0;  // rig time of this attempt
};

// Fetches what `state` still lacks of recording `info`; `state` keeps what arrived, whatever the
// outcome, so a failed attempt can be resumed. Verifies the CRC-32C when complete.
Result<DownloadReport> fetch_recording(ModuleClient& client, const fw::RecordingInfo& info,
                                       DownloadState& state, const DownloadOptions& options = {});

// Looks the recording up in the module's listing and downloads it to `out`: the bytes go to
// `out`.part (with a map in `out`.part.map, so a later call resumes), and `out` appears, by an
// fsync'ed rename, only when the whole file's CRC-32C matched the listing. A crash never leaves an
// `out` that looks complete.
Result<DownloadReport> download_recording(ModuleClient& client, const std::string& name,
                                          const std::filesystem::path& out,
                                          const DownloadOptions& options = {});

// Partial-state persistence (used by download_recording; exposed for tests).
void save_partial(const DownloadState& state, const std::filesystem::path& out);
bool load_partial(const std::filesystem::path& out, const fw::RecordingInfo& info,
                  DownloadState& state);

}  // namespace imurig::rig::module
