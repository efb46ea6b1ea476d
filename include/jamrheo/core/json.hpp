#pragma once
// The two JSON scalars jamrheo writes (`jamrheo keys`, exponents.json): strings and numbers.
#include <cmath>
#include <cstdio>
#include <string>

namespace jamrheo {

/// A JSON string literal: quotes, backslashes and control characters escaped.
inline std::string json_string(const std::string& v) {
  std::string out = "\"";
  for (const char c : v) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += b;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

/// A JSON number to the last digit (17 significant), or null where it is not finite or unbounded
/// (|x| >= 1e308).
inline std::string json_number(double x) {
  if (!std::isfinite(x) || std::abs(x) >= 1e308) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

}  // namespace jamrheo
