#include "firmware-protocol/response_cache.hpp"

namespace imurig::fw {

std::span<const std::uint8_t> ResponseCache::find(MessageType request_type,
                                                  std::uint16_t request_id) const {
  for (const Entry& e : entries_) {
    if (e.used && e.type == request_type && e.request_id == request_id) {
      return std::span<const std::uint8_t>(e.frame).first(e.size);
    }
  }
  return {};
}

bool ResponseCache::store(MessageType request_type, std::uint16_t request_id,
                          std::span<const std::uint8_t> frame) {
  if (frame.size() > kMaxCachedFrameSize) return false;
  Entry* slot = nullptr;
  for (Entry& e : entries_) {
    if (e.used && e.type == request_type && e.request_id == request_id) slot = &e;
  }
  if (slot == nullptr) {
    slot = &entries_[next_];
    next_ = (next_ + 1) % entries_.size();
  }
  slot->used = true;
  slot->type = request_type;
  slot->request_id = request_id;
  slot->size = static_cast<std::uint16_t>(frame.size());
  for (std::size_t i = 0; i < frame.size(); ++i) slot->frame[i] = frame[i];
  return true;
}

void ResponseCache::clear() {
  for (Entry& e : entries_) e.used = false;
  next_ = 0;
}

}  // namespace imurig::fw
