#include "firmware-protocol/firmware/recording_table.hpp"

#include "firmware-protocol/byte_io.hpp"
#include "firmware-protocol/crc32.hpp"

namespace imurig::fw {
namespace {

constexpr std::array<std::uint8_t, 4> kInfoMagic = {'I', 'M', 'R', 'I'};
// Version 2: the check value is CRC-32C (PROTOCOL.md §3.10). A version-1 summary (a plain CRC-32)
// does not decode, so its recording is re-scanned and summarised again.
constexpr std::uint8_t kInfoVersion = 2;
constexpr std::size_t kDigits = 7;

hal::FileName numbered_name(std::uint32_t number, std::string_view extension) {
  std::array<char, hal::kMaxFileNameLength> text{};
  text[0] = 'R';
  for (std::size_t i = 0; i < kDigits; ++i) {
    text[kDigits - i] = static_cast<char>('0' + number % 10);
    number /= 10;
  }
  text[kDigits + 1] = '.';
  for (std::size_t i = 0; i < 3; ++i) text[kDigits + 2 + i] = extension[i];
  hal::FileName name;
  name.assign(std::string_view(text.data(), text.size()));
  return name;
}

}  // namespace

hal::FileName data_file_name(std::uint32_t number) {
  return numbered_name(number, "IMR");
}

hal::FileName info_file_name(std::uint32_t number) {
  return numbered_name(number, "INF");
}

bool parse_data_file_name(std::string_view name, std::uint32_t& number) {
  if (name.size() != hal::kMaxFileNameLength) return false;
  if ((name[0] != 'R' && name[0] != 'r') || name[kDigits + 1] != '.') return false;
  const std::string_view ext = name.substr(kDigits + 2);
  auto upper = [](char c) { return c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c; };
  if (upper(ext[0]) != 'I' || upper(ext[1]) != 'M' || upper(ext[2]) != 'R') return false;
  std::uint32_t n = 0;
  for (std::size_t i = 1; i <= kDigits; ++i) {
    if (name[i] < '0' || name[i] > '9') return false;
    n = n * 10 + static_cast<std::uint32_t>(name[i] - '0');
  }
  if (n == 0) return false;
  number = n;
  return true;
}

std::size_t encode_info(const RecordingInfo& info, std::span<std::uint8_t> out) {
  ByteWriter w(out);
  w.bytes(kInfoMagic);
  w.u8(kInfoVersion);
  w.u8(info.flags);
  w.u32(info.size_bytes);
  w.u32(info.imu_samples);
  w.u32(info.mag_samples);
  w.u32(info.crc32c);
  w.u8(static_cast<std::uint8_t>(info.name.size()));
  for (char c : info.name.view()) w.u8(static_cast<std::uint8_t>(c));
  if (!w.ok()) return 0;
  w.u32(crc32(w.written()));
  return w.ok() ? w.size() : 0;
}

bool decode_info(std::span<const std::uint8_t> in, RecordingInfo& info) {
  ByteReader r(in);
  const std::span<const std::uint8_t> magic = r.bytes(kInfoMagic.size());
  if (!r.ok()) return false;
  for (std::size_t i = 0; i < kInfoMagic.size(); ++i) {
    if (magic[i] != kInfoMagic[i]) return false;
  }
  if (r.u8() != kInfoVersion) return false;
  RecordingInfo out;
  out.flags = r.u8();
  out.size_bytes = r.u32();
  out.imu_samples = r.u32();
  out.mag_samples = r.u32();
  out.crc32c = r.u32();
  const std::uint8_t length = r.u8();
  if (length > kMaxNameLength) return false;
  const std::span<const std::uint8_t> chars = r.bytes(length);
  if (!r.ok()) return false;
  const std::size_t body = r.position();
  const std::uint32_t crc = r.u32();
  if (!r.ok() || crc != crc32(in.first(body))) return false;
  std::array<char, kMaxNameLength> text{};
  for (std::size_t i = 0; i < length; ++i) text[i] = static_cast<char>(chars[i]);
  const std::string_view name(text.data(), length);
  if (!is_valid_recording_name(name)) return false;
  out.name.assign(name);
  info = out;
  return true;
}

int RecordingTable::find(std::string_view name) const {
  for (std::size_t i = 0; i < count_; ++i) {
    if (entries_[i].info.name.view() == name) return static_cast<int>(i);
  }
  return -1;
}

int RecordingTable::find_number(std::uint32_t number) const {
  for (std::size_t i = 0; i < count_; ++i) {
    if (entries_[i].number == number) return static_cast<int>(i);
  }
  return -1;
}

StoredRecording* RecordingTable::add(std::uint32_t number, const RecordingName& name) {
  if (full()) return nullptr;
  StoredRecording& e = entries_[count_++];
  e = StoredRecording{};
  e.number = number;
  e.info.name = name;
  if (number > highest_number_) highest_number_ = number;
  ++generation_;
  return &e;
}

void RecordingTable::remove(std::size_t index) {
  if (index >= count_) return;
  for (std::size_t i = index + 1; i < count_; ++i) entries_[i - 1] = entries_[i];
  --count_;
  entries_[count_] = StoredRecording{};
  ++generation_;
}

void RecordingTable::clear() {
  for (std::size_t i = 0; i < count_; ++i) entries_[i] = StoredRecording{};
  count_ = 0;
  highest_number_ = 0;
  ++generation_;
}

int RecordingTable::first_unsummarized() const {
  for (std::size_t i = 0; i < count_; ++i) {
    if (!entries_[i].summarized) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace imurig::fw
