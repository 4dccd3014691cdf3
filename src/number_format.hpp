// Shortest round-trip text for doubles (std::to_chars): what the JSON writer and error messages print.
#pragma once

#include <charconv>
#include <string>

namespace contactfuse {

/// Appends the shortest decimal that parses back to exactly `value` (finite values only).
inline void append_number(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

inline std::string format_number(double value) {
  std::string out;
  append_number(out, value);
  return out;
}

}  // namespace contactfuse
