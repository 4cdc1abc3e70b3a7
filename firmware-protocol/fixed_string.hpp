// A string of at most N characters in a fixed array: recording names in messages and file headers
// without heap. Freestanding.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace imurig::fw {

template <std::size_t N>
class FixedString {
  static_assert(N > 0 && N <= 255, "the size is serialised in one byte");

 public:
  static constexpr std::size_t kCapacity = N;

  constexpr FixedString() = default;

  /// The string, or nullopt if `text` is longer than N (never truncates silently).
  static constexpr std::optional<FixedString> make(std::string_view text) {
    FixedString s;
    if (!s.assign(text)) return std::nullopt;
    return s;
  }

  /// Replaces the contents; false (contents unchanged) if `text` is longer than N.
  constexpr bool assign(std::string_view text) {
    if (text.size() > N) return false;
    chars_ = {};
    for (std::size_t i = 0; i < text.size(); ++i) chars_[i] = text[i];
    size_ = static_cast<std::uint8_t>(text.size());
    return true;
  }

  constexpr std::string_view view() const { return std::string_view(chars_.data(), size_); }
  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }

  friend constexpr bool operator==(const FixedString& a, const FixedString& b) {
    return a.view() == b.view();
  }

 private:
  std::array<char, N> chars_{};  // unused tail kept zero, so copies compare and hash cleanly
  std::uint8_t size_ = 0;
};

}  // namespace imurig::fw
