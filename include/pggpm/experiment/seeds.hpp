// SPDX-License-Identifier: MIT
#pragma once
// Seed lists for the comparison tools: "7", "0-9" (inclusive range), "1,3,5", "0-4,10,20-22".
// Whitespace around items is allowed; duplicates, empty items, reversed ranges and
// anything that is not a non-negative decimal integer are errors naming the bad item.

#include <cctype>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

namespace pggpm::experiment {

namespace detail {
/// At most `max` characters of `s` for an error message (a huge argument is not echoed whole).
inline std::string excerpt(std::string_view s, std::size_t max = 64) {
  if (s.size() <= max) return std::string(s);
  return std::string(s.substr(0, max)) + "... (" + std::to_string(s.size()) + " characters)";
}
inline std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

inline std::uint64_t parse_seed(std::string_view item, std::string_view whole) {
  const std::string_view t = trim(item);
  if (t.empty()) throw std::invalid_argument("seeds '" + excerpt(whole) + "': empty seed");
  std::uint64_t v = 0;
  for (char c : t) {
    if (c < '0' || c > '9')
      throw std::invalid_argument("seeds '" + excerpt(whole) + "': '" + excerpt(t) + "' is not a non-negative integer");
    const std::uint64_t d = static_cast<std::uint64_t>(c - '0');
    if (v > (UINT64_MAX - d) / 10)
      throw std::invalid_argument("seeds '" + excerpt(whole) + "': '" + excerpt(t) + "' is too large");
    v = v * 10 + d;
  }
  return v;
}
}  // namespace detail

/// Parses a seed list (see above) in the order given. At most `max_count` seeds.
inline std::vector<std::uint64_t> parse_seeds(std::string_view text, std::size_t max_count = 1000000) {
  std::vector<std::uint64_t> out;
  std::unordered_set<std::uint64_t> seen;  // linear time: one hash lookup per seed
  if (detail::trim(text).empty()) throw std::invalid_argument("seeds: the list is empty");
  std::size_t begin = 0;
  while (begin <= text.size()) {
    std::size_t end = text.find(',', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view item = text.substr(begin, end - begin);
    const std::size_t dash = item.find('-');
    std::uint64_t lo, hi;
    if (dash == std::string_view::npos) {
      lo = hi = detail::parse_seed(item, text);
    } else {
      lo = detail::parse_seed(item.substr(0, dash), text);
      hi = detail::parse_seed(item.substr(dash + 1), text);
      if (hi < lo)
        throw std::invalid_argument("seeds '" + detail::excerpt(text) + "': range '" +
                                    detail::excerpt(detail::trim(item)) + "' runs backwards");
    }
    if (hi - lo >= max_count || out.size() + (hi - lo + 1) > max_count)
      throw std::invalid_argument("seeds '" + detail::excerpt(text) + "': more than " + std::to_string(max_count) +
                                  " seeds");
    for (std::uint64_t s = lo;; ++s) {
      if (!seen.insert(s).second)
        throw std::invalid_argument("seeds '" + detail::excerpt(text) + "': seed " + std::to_string(s) +
                                    " appears twice");
      out.push_back(s);
      if (s == hi) break;
    }
    begin = end + 1;
  }
  return out;
}

}  // namespace pggpm::experiment
