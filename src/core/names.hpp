#pragma once

// One name table per enum, next to the enum: parsing and printing use the same words.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace rampmerge {

template <class E, size_t N>
struct NameTable {
  std::array<std::pair<E, std::string_view>, N> entries;

  // The word of a value ("?" for a value outside the table).
  constexpr std::string_view name(E value) const {
    for (const auto& [v, n] : entries) {
      if (v == value) return n;
    }
    return "?";
  }
  // The value of a word, or nullopt.
  constexpr std::optional<E> parse(std::string_view word) const {
    for (const auto& [v, n] : entries) {
      if (n == word) return v;
    }
    return std::nullopt;
  }
  // Every word, in table order, between sep ("a, b, c").
  std::string words(std::string_view sep = ", ") const {
    std::string s;
    for (const auto& [v, n] : entries) {
      if (!s.empty()) s += sep;
      s += n;
    }
    return s;
  }
  constexpr size_t size() const { return N; }
};

}  // namespace rampmerge
