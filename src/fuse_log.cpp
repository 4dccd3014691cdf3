#include "fuse_log.hpp"

#include <algorithm>
#include <initializer_list>

#include <nlohmann/json.hpp>

#include "text_format.hpp"

namespace contactfuse {
namespace {

using nlohmann::json;

// A record is an object of arrays of [x, y, z] arrays: nothing deeper is valid. Refusing deeper
// nesting while parsing also keeps nlohmann's recursive destructor and dump() off a deep stack.
constexpr int kMaxDepth = 3;

/// A short description of a value for a message: scalars as they are, containers by size (a value
/// from the input can be arbitrarily large).
std::string describe(const json& value) {
  if (value.is_array()) return "an array of " + std::to_string(value.size());
  if (value.is_object()) return "an object";
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

void reject_unknown_fields(const json& record, std::initializer_list<const char*> allowed, const char* kind) {
  for (const auto& item : record.items()) {
    const bool known = std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return item.key() == a; });
    if (!known) throw InputError("unknown field " + json_quoted(item.key()) + " in a " + kind + " record");
  }
}

const json& require(const json& record, const char* field, const char* kind) {
  const auto it = record.find(field);
  if (it == record.end()) throw InputError(std::string("missing field '") + field + "' in a " + kind + " record");
  return *it;
}

double number(const json& value, const std::string& what) {
  if (!value.is_number()) throw InputError(what + " must be a number, got " + value.type_name());
  return value.get<double>();
}

std::string text(const json& value, const std::string& what) {
  if (!value.is_string()) throw InputError(what + " must be a string, got " + value.type_name());
  std::string s = value.get<std::string>();
  if (s.empty()) throw InputError(what + " must not be empty");
  return s;
}

/// An array of [a, b, c] number triples, appended to the three vectors.
void triples(const json& value, const char* field, std::vector<double>& a, std::vector<double>& b,
             std::vector<double>& c) {
  if (!value.is_array()) throw InputError(std::string(field) + " must be an array of [x, y, z], got " + value.type_name());
  a.reserve(value.size()), b.reserve(value.size()), c.reserve(value.size());
  std::size_t i = 0;
  for (const json& t : value) {
    if (!t.is_array() || t.size() != 3 || !t[0].is_number() || !t[1].is_number() || !t[2].is_number())
      throw InputError(std::string(field) + "[" + std::to_string(i) + "] must be an array of 3 numbers, got " + describe(t));
    a.push_back(t[0].get<double>()), b.push_back(t[1].get<double>()), c.push_back(t[2].get<double>());
    ++i;
  }
}

void parse_header(const json& record, FuseRecord& out) {
  reject_unknown_fields(record, {"sources"}, "header");
  const json& list = record["sources"];
  if (!list.is_array()) throw InputError(std::string("sources must be an array of strings, got ") + list.type_name());
  out.kind = FuseRecord::Kind::kHeader;
  out.sources.clear();
  for (std::size_t i = 0; i < list.size(); ++i) {
    std::string name = text(list[i], "sources[" + std::to_string(i) + "]");
    if (std::find(out.sources.begin(), out.sources.end(), name) != out.sources.end())
      throw InputError("sources lists " + json_quoted(name) + " twice");
    out.sources.push_back(std::move(name));
  }
}

void parse_detach(const json& record, FuseRecord& out) {
  reject_unknown_fields(record, {"t", "source", "detach"}, "detach");
  const json& flag = record["detach"];
  if (!flag.is_boolean() || !flag.get<bool>()) throw InputError("detach must be true, got " + describe(flag));
  out.kind = FuseRecord::Kind::kDetach;
  out.cloud = HypothesisCloud{};
  out.cloud.t_s = number(require(record, "t", "detach"), "t");
  out.cloud.source = text(require(record, "source", "detach"), "source");
}

void parse_cloud(const json& record, FuseRecord& out) {
  reject_unknown_fields(record, {"t", "source", "type", "points", "likelihood", "force"}, "cloud");
  out.kind = FuseRecord::Kind::kCloud;
  HypothesisCloud& c = out.cloud;
  c = HypothesisCloud{};
  c.t_s = number(require(record, "t", "cloud"), "t");
  c.source = text(require(record, "source", "cloud"), "source");
  if (const auto it = record.find("type"); it != record.end()) {
    if (!parse_hypothesis_type(text(*it, "type"), c.type))
      throw InputError("type must be \"regular\", \"support\" or \"null\", got " + describe(*it));
  }
  triples(require(record, "points", "cloud"), "points", c.x_m, c.y_m, c.z_m);
  const std::size_t n = c.size();
  const json& p = require(record, "likelihood", "cloud");
  if (p.is_number()) {
    const double all = p.get<double>();
    // Checked here as well: with no points the integrator would never see the value.
    if (!(all >= 0.0 && all <= 1.0)) throw InputError("likelihood " + format_number(all) + " is outside [0, 1]");
    c.likelihood.assign(n, all);  // one value for every point
  } else if (p.is_array()) {
    if (p.size() != n)
      throw InputError("likelihood has " + std::to_string(p.size()) + " values for " + std::to_string(n) + " points");
    c.likelihood.reserve(n);
    for (std::size_t i = 0; i < n; ++i) c.likelihood.push_back(number(p[i], "likelihood[" + std::to_string(i) + "]"));
  } else {
    throw InputError(std::string("likelihood must be a number or an array of numbers, got ") + p.type_name());
  }
  if (const auto it = record.find("force"); it != record.end()) {
    triples(*it, "force", c.fx_n, c.fy_n, c.fz_n);
    if (c.fx_n.size() != n)
      throw InputError("force has " + std::to_string(c.fx_n.size()) + " vectors for " + std::to_string(n) + " points");
  }
}

}  // namespace

void parse_fuse_record(std::string_view line, FuseRecord& out) {
  // nlohmann stops at a NUL as if the input ended there: the rest of the line would go unread.
  if (const auto nul = line.find('\0'); nul != std::string_view::npos)
    throw InputError("record contains a NUL byte at column " + std::to_string(nul + 1));
  json record;
  std::vector<std::string> keys;  // top-level keys seen so far: a repeated key would silently win
  const json::parser_callback_t check = [&](int depth, json::parse_event_t event, json& parsed) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
        depth >= kMaxDepth)
      throw InputError("record is nested deeper than a cloud's [[x, y, z], ...] allows");
    if (event == json::parse_event_t::key && depth == 1) {
      const auto& key = parsed.get_ref<const std::string&>();
      if (std::find(keys.begin(), keys.end(), key) != keys.end()) throw InputError("field " + json_quoted(key) + " appears twice");
      keys.push_back(key);
    }
    return true;
  };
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
  if (record.contains("sources")) return parse_header(record, out);
  if (record.contains("detach")) return parse_detach(record, out);
  parse_cloud(record, out);
}

}  // namespace contactfuse
