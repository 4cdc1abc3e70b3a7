// "Did you mean …?" for misspelt keys and names: the closest candidate by edit distance.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace imurig::seq {

/// Optimal-string-alignment distance (Levenshtein plus adjacent transpositions, so "rate_pds"
/// is one edit from "rate_dps"), case-sensitive.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// A candidate that `word` (3 or more letters) begins up to an '_' ("rate" → "rate_dps") first;
/// else the candidate closest to `word`, if it is close enough to be a plausible misspelling: at
/// most max(2, length/3) edits, or else an abbreviation of it (its letters in order, same first two
/// letters: "rate" → "rate_dps", "revs" → "revolutions"). Ties go to the earlier candidate.
std::optional<std::string_view> closest_match(std::string_view word,
                                              std::span<const std::string_view> candidates);

/// " (did you mean 'x'?)" when there is a close match, else "; expected one of: a, b, c".
std::string suggestion_suffix(std::string_view word, std::span<const std::string_view> candidates);

}  // namespace imurig::seq
