#pragma once
// The names of an enumeration's values as written in protocol files and HDF5 attributes: one
// table per enumeration owns them, and parsing, printing and the list in error messages all read it.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace jamrheo {

template <class E, std::size_t N>
struct NameTable {
  std::array<std::pair<E, std::string_view>, N> entries;

  constexpr std::string_view name(E e) const {
    for (const auto& [k, n] : entries)
      if (k == e) return n;
    return "?";
  }
  constexpr std::optional<E> parse(std::string_view s) const {
    for (const auto& [k, n] : entries)
      if (n == s) return k;
    return std::nullopt;
  }
  /// "a, b, c".
  std::string list() const {
    std::string out;
    for (const auto& [k, n] : entries) {
      if (!out.empty()) out += ", ";
      out += n;
    }
    return out;
  }
};

}  // namespace jamrheo
