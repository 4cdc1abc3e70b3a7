// The module's table of recordings on the card, and how they are stored (docs/firmware.md,
// "Storage"). Recording n is two 8.3 files, so a plain FAT library serves:
//   R<nnnnnnn>.IMR  the recording file (recording_format.hpp), exactly what a download delivers;
//                   its header block carries the recording's name
//   R<nnnnnnn>.INF  a summary written when the recording is closed (or recovered after a power
//                   loss): size, sample counts and CRC-32C of the whole .IMR, so listing needs no
//                   full-file read. Layout (little endian): magic "IMRI", version u8 (2),
//                   flags u8, size u32, imu u32, mag u32, crc32c u32, name (u8 length + chars),
//                   CRC-32 of everything before it.
// Freestanding.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware-protocol/firmware/hal.hpp"
#include "firmware-protocol/messages.hpp"

namespace imurig::fw {

inline constexpr std::size_t kMaxRecordings = 64;
inline constexpr std::uint32_t kMaxFileNumber = 9'999'999;
inline constexpr std::size_t kInfoMaxSize = 4 + 1 + 1 + 16 + 1 + kMaxNameLength + 4;

hal::FileName data_file_name(std::uint32_t number);
hal::FileName info_file_name(std::uint32_t number);
/// The number of an "R<nnnnnnn>.IMR" name; false for any other name.
bool parse_data_file_name(std::string_view name, std::uint32_t& number);

/// The summary bytes (≤ kInfoMaxSize): the size written.
std::size_t encode_info(const RecordingInfo& info, std::span<std::uint8_t> out);
bool decode_info(std::span<const std::uint8_t> in, RecordingInfo& info);

struct StoredRecording {
  std::uint32_t number = 0;
  RecordingInfo info;       // info.flags: kRecordingActive while being written
  bool summarized = false;  // info is known (from its .INF, a recovery scan or the writer)
};

class RecordingTable {
 public:
  std::size_t size() const { return count_; }
  bool full() const { return count_ == kMaxRecordings; }
  StoredRecording& at(std::size_t i) { return entries_[i]; }
  const StoredRecording& at(std::size_t i) const { return entries_[i]; }
  /// Index of the recording named `name`, or -1.
  int find(std::string_view name) const;
  /// Index of the recording with file number `number`, or -1.
  int find_number(std::uint32_t number) const;
  /// Appends an entry (nullptr if full); entries stay in creation order.
  StoredRecording* add(std::uint32_t number, const RecordingName& name);
  void remove(std::size_t index);
  void clear();
  /// One more than the largest number used since the table was filled (1 for an empty card):
  /// a deleted recording's number is not handed out again before the next boot, so a host
  /// never meets a new recording under an old file's number within a session.
  std::uint32_t next_number() const { return highest_number_ + 1; }
  /// Changes whenever an entry is added or removed (ListRecordingsResponse::generation).
  std::uint32_t generation() const { return generation_; }
  /// The first entry that still needs a recovery scan, or -1.
  int first_unsummarized() const;

 private:
  std::array<StoredRecording, kMaxRecordings> entries_{};
  std::size_t count_ = 0;
  std::uint32_t generation_ = 1;
  std::uint32_t highest_number_ = 0;
};

}  // namespace imurig::fw
