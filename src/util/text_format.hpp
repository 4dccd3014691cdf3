// Text for output and messages: shortest round-trip numbers (std::to_chars) and JSON string literals.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace contactfuse {

/// Appends the shortest decimal that parses back to exactly `value` (finite values only).
inline void append_number(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

/// append_number for logs that are read back: -0 is written "-0.0", since JSON's "-0" is the integer 0
/// to a reader and would lose the sign. Other values as append_number (finite values only).
inline void append_log_number(std::string& out, double value) {
  if (value == 0.0 && std::signbit(value)) {
    out += "-0.0";
    return;
  }
  append_number(out, value);
}

inline std::string format_number(double value) {
  std::string out;
  append_number(out, value);
  return out;
}

/// Appends the JSON array [x, y, z] of shortest round-trip numbers; `separator` between them (","
/// in compact output, ", " in logs meant to be read).
inline void append_triple(std::string& out, double x, double y, double z, const char* separator = ",") {
  out += '[';
  append_number(out, x);
  out += separator;
  append_number(out, y);
  out += separator;
  append_number(out, z);
  out += ']';
}

/// Appends `text` as a JSON string literal, quotes included: control characters are escaped, so the
/// result is always one line.
inline void append_json_string(std::string& out, const std::string& text) {
  out += '"';
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", c);
      out += escape;
    } else {
      out += ch;
    }
  }
  out += '"';
}

/// `text` as a JSON string literal: how names from the input appear in messages.
inline std::string json_quoted(const std::string& text) {
  std::string out;
  append_json_string(out, text);
  return out;
}

}  // namespace contactfuse
