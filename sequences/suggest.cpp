#include "sequences/suggest.hpp"

#include <algorithm>
#include <vector>

namespace imurig::seq {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // Three rolling rows of the dynamic programme: prev2 is needed for the transposition.
  std::vector<std::size_t> prev2(b.size() + 1), prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        cur[j] = std::min(cur[j], prev2[j - 2] + 1);
    }
    std::swap(prev2, prev);
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::optional<std::string_view> closest_match(std::string_view word,
                                              std::span<const std::string_view> candidates) {
  if (word.empty()) return std::nullopt;
  // A key cut short at a word boundary ("rate" for "rate_dps") is meant, even when another key is
  // fewer edits away ("name").
  if (word.size() >= 3) {
    for (std::string_view c : candidates) {
      if (c.size() > word.size() && c.substr(0, word.size()) == word && c[word.size()] == '_') {
        return c;
      }
    }
  }
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  std::optional<std::string_view> best;
  std::size_t best_distance = limit + 1;
  for (std::string_view c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  if (best) return best;
  // A truncated or abbreviated key ("rate" for "rate_dps", "revs" for "revolutions") is far in
  // edits but obviously meant: every letter of it appears in order in the candidate, which
  // starts with the same two letters.
  if (word.size() < 3) return std::nullopt;
  for (std::string_view c : candidates) {
    if (c.size() <= word.size() || c.substr(0, 2) != word.substr(0, 2)) continue;
    std::size_t k = 0;
    for (char ch : c) {
      if (k < word.size() && ch == word[k]) ++k;
    }
    if (k == word.size()) return c;
  }
  return std::nullopt;
}

std::string suggestion_suffix(std::string_view word, std::span<const std::string_view> candidates) {
  if (const auto match = closest_match(word, candidates)) {
    return " (did you mean '" + std::string(*match) + "'?)";
  }
  std::string out = "; expected one of: ";
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (i) out += ", ";
    out += candidates[i];
  }
  return out;
}

}  // namespace imurig::seq
