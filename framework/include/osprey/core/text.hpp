// Small text helpers for user-facing messages.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace osprey::text {

/// Levenshtein edit distance.
std::size_t edit_distance(std::string_view a, std::string_view b);
/// The candidate nearest to `name`, if it is close enough to be a plausible typo; else "".
std::string nearest(std::string_view name, const std::vector<std::string>& candidates);
/// " (did you mean 'x'?)" or "" — for appending to an error message.
std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates);
/// "'a', 'b', 'c'".
std::string quoted_list(const std::vector<std::string>& items);

}  // namespace osprey::text
