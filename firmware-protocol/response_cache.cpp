#include "firmware-protocol/response_cache.hpp"

#include "firmware-protocol/crc32.hpp"

namespace imurig::fw {

RequestKey request_key(MessageType type, std::uint16_t request_id,
                       std::span<const std::uint8_t> payload) {
  RequestKey key;
  key.type = type;
  key.request_id = request_id;
  key.payload_size = static_cast<std::uint16_t>(payload.size());
  key.payload_crc = crc32(payload);
  return key;
}

std::span<const std::uint8_t> ResponseCache::find(const RequestKey& key) const {
  for (const Entry& e : entries_) {
    if (e.used && e.key == key) return std::span<const std::uint8_t>(e.frame).first(e.size);
  }
  return {};
}

bool ResponseCache::store(const RequestKey& key, std::span<const std::uint8_t> frame) {
  if (frame.size() > kMaxCachedFrameSize) return false;
  Entry* slot = nullptr;
  for (Entry& e : entries_) {
    if (e.used && e.key == key) slot = &e;
  }
  if (slot == nullptr) {
    slot = &entries_[next_];
    next_ = (next_ + 1) % entries_.size();
  }
  slot->used = true;
  slot->key = key;
  slot->size = static_cast<std::uint16_t>(frame.size());
  for (std::size_t i = 0; i < frame.size(); ++i) slot->frame[i] = frame[i];
  return true;
}

void ResponseCache::clear() {
  for (Entry& e : entries_) e.used = false;
  next_ = 0;
}

}  // namespace imurig::fw
