// Reading JSON Lines records with nlohmann, shared by the fuse log and the sensor log: one parse that
// refuses what would otherwise be dropped without a word (a NUL byte, a repeated key, deeper nesting
// than the format has), and field accessors whose InputError names the field.
// Thread-safety: pure functions.
#pragma once

#include <algorithm>
#include <initializer_list>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include <nlohmann/json.hpp>

#include "contactfuse/core/types.hpp"
#include "util/text_format.hpp"

namespace contactfuse::json_fields {

using nlohmann::json;

/// A short description of a value for a message: scalars as they are, containers by size (a value
/// from the input can be arbitrarily large).
inline std::string describe(const json& value) {
  if (value.is_array()) return "an array of " + std::to_string(value.size());
  if (value.is_object()) return "an object";
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

/// Parses one line into an object. `max_depth` is the deepest container nesting the format has;
/// refusing deeper nesting while parsing also keeps nlohmann's recursive destructor off a deep stack.
inline json parse_record(std::string_view line, int max_depth, const char* nesting_hint) {
  // nlohmann stops at a NUL as if the input ended there: the rest of the line would go unread.
  if (const auto nul = line.find('\0'); nul != std::string_view::npos)
    throw InputError("record contains a NUL byte at column " + std::to_string(nul + 1));
  // Keys of each open object: a repeated key would silently win. Hashed: a joints record may name 1e5.
  std::vector<std::unordered_set<std::string>> keys;
  const json::parser_callback_t check = [&](int depth, json::parse_event_t event, json& parsed) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) && depth >= max_depth)
      throw InputError(std::string("record is nested deeper than ") + nesting_hint + " allows");
    if (event == json::parse_event_t::object_start) {
      keys.resize(static_cast<std::size_t>(depth) + 1);
      keys.back().clear();
    }
    if (event == json::parse_event_t::key && depth >= 1 && static_cast<std::size_t>(depth) <= keys.size()) {
      std::unordered_set<std::string>& seen = keys[static_cast<std::size_t>(depth) - 1];
      const auto& key = parsed.get_ref<const std::string&>();
      if (!seen.insert(key).second) throw InputError("field " + json_quoted(key) + " appears twice");
    }
    return true;
  };
  json record;
  try {
    record = json::parse(line.begin(), line.end(), check);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number like 1e999
    // Drop nlohmann's "[json.exception.parse_error.101] " prefix: the reason is what matters.
    std::string what = e.what();
    if (const auto pos = what.find("] "); what.rfind("[json.exception", 0) == 0 && pos != std::string::npos)
      what.erase(0, pos + 2);
    throw InputError("malformed JSON: " + what);
  }
  if (!record.is_object()) throw InputError(std::string("record must be a JSON object, got ") + record.type_name());
  return record;
}

inline void reject_unknown_fields(const json& record, std::initializer_list<const char*> allowed,
                                  const std::string& kind) {
  for (const auto& item : record.items()) {
    const bool known = std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return item.key() == a; });
    if (!known) throw InputError("unknown field " + json_quoted(item.key()) + " in a " + kind + " record");
  }
}

inline const json& require(const json& record, const char* field, const std::string& kind) {
  const auto it = record.find(field);
  if (it == record.end()) throw InputError(std::string("missing field '") + field + "' in a " + kind + " record");
  return *it;
}

inline double number(const json& value, const std::string& what) {
  if (!value.is_number()) throw InputError(what + " must be a number, got " + value.type_name());
  return value.get<double>();
}

inline std::string text(const json& value, const std::string& what) {
  if (!value.is_string()) throw InputError(what + " must be a string, got " + value.type_name());
  std::string s = value.get<std::string>();
  if (s.empty()) throw InputError(what + " must not be empty");
  return s;
}

/// An array of [a, b, c] number triples, appended to the three vectors.
inline void triples(const json& value, const char* field, std::vector<double>& a, std::vector<double>& b,
                    std::vector<double>& c) {
  if (!value.is_array())
    throw InputError(std::string(field) + " must be an array of [x, y, z], got " + value.type_name());
  a.reserve(value.size()), b.reserve(value.size()), c.reserve(value.size());
  std::size_t i = 0;
  for (const json& t : value) {
    if (!t.is_array() || t.size() != 3 || !t[0].is_number() || !t[1].is_number() || !t[2].is_number())
      throw InputError(std::string(field) + "[" + std::to_string(i) + "] must be an array of 3 numbers, got " +
                       describe(t));
    a.push_back(t[0].get<double>()), b.push_back(t[1].get<double>()), c.push_back(t[2].get<double>());
    ++i;
  }
}

}  // namespace contactfuse::json_fields
