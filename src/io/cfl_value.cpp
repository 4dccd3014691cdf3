#include "io/cfl_value.hpp"

#include <cmath>
#include <limits>

#include "io/cfl_format.hpp"
#include "io/json_fields.hpp"
#include "util/utf8.hpp"

namespace contactfuse::cfl {
namespace {

using nlohmann::json;

enum Tag : std::uint8_t {
  kNull = 0,
  kFalse = 1,
  kTrue = 2,
  kInteger = 3,
  kUnsigned = 4,
  kFloat = 5,
  kString = 6,
  kArray = 7,
  kObject = 8,
  kFloatColumn = 9,  ///< u32 n, n f64
  kTripleColumns = 10,  ///< u32 n, then x, y, z: n f64 each (an array of n [x, y, z] float arrays)
};

void count(std::string& out, std::size_t n) {
  if (n > std::numeric_limits<std::uint32_t>::max()) throw InputError("a value with more than 2^32 - 1 elements");
  append(out, static_cast<std::uint32_t>(n));
}

bool all_floats(const json& a) {
  for (const json& v : a)
    if (!v.is_number_float()) return false;
  return true;
}

bool all_float_triples(const json& a) {
  for (const json& v : a)
    if (!v.is_array() || v.size() != 3 || !all_floats(v)) return false;
  return true;
}

void encode(const json& v, std::string& out) {
  switch (v.type()) {
    case json::value_t::null: out += char(kNull); return;
    case json::value_t::boolean: out += char(v.get<bool>() ? kTrue : kFalse); return;
    case json::value_t::number_integer:  // "-0" is the integer 0 to the reader: stored as 0 is, unsigned
      if (v.get<std::int64_t>() >= 0)
        out += char(kUnsigned), append(out, v.get<std::uint64_t>());
      else
        out += char(kInteger), append(out, v.get<std::int64_t>());
      return;
    case json::value_t::number_unsigned: out += char(kUnsigned), append(out, v.get<std::uint64_t>()); return;
    case json::value_t::number_float: out += char(kFloat), append(out, v.get<double>()); return;
    case json::value_t::string: {
      const auto& s = v.get_ref<const std::string&>();
      out += char(kString), count(out, s.size()), out += s;
      return;
    }
    case json::value_t::array:
      if (!v.empty() && all_floats(v)) {
        out += char(kFloatColumn), count(out, v.size());
        for (const json& x : v) append(out, x.get<double>());
      } else if (!v.empty() && all_float_triples(v)) {
        out += char(kTripleColumns), count(out, v.size());
        for (std::size_t k = 0; k < 3; ++k)
          for (const json& t : v) append(out, t[k].get<double>());
      } else {
        out += char(kArray), count(out, v.size());
        for (const json& x : v) encode(x, out);
      }
      return;
    case json::value_t::object:
      out += char(kObject), count(out, v.size());
      for (const auto& [key, value] : v.items()) {
        count(out, key.size()), out += key;
        encode(value, out);
      }
      return;
    case json::value_t::binary:
    case json::value_t::discarded: break;
  }
  throw InputError("a value JSON text cannot hold");
}

class Decoder {
 public:
  Decoder(std::span<const std::byte> bytes, int max_depth) : bytes_(bytes), max_depth_(max_depth) {}

  json value(int depth) {
    const auto tag = static_cast<Tag>(read<std::uint8_t>());
    switch (tag) {
      case kNull: return nullptr;
      case kFalse: return false;
      case kTrue: return true;
      case kInteger: return read<std::int64_t>();
      case kUnsigned: return read<std::uint64_t>();
      case kFloat: return finite(read<double>());
      case kString: return text(read<std::uint32_t>(), "a string");
      case kArray:
      case kObject:
      case kFloatColumn:
      case kTripleColumns: break;
      default:
        throw InputError("unknown value tag " + std::to_string(int(tag)) + " at byte " + std::to_string(at_ - 1) +
                         " of the payload");
    }
    if (depth >= max_depth_)
      throw InputError("the record is nested deeper than " + std::to_string(max_depth_) + " levels");
    const auto n = read<std::uint32_t>();
    // Every element takes at least one byte (an object member five): a count the payload cannot hold
    // is refused before anything is built for it.
    if (tag == kArray && n > bytes_.size() - at_)
      throw InputError("an array of " + std::to_string(n) + " values in a shorter payload");
    if (tag == kObject && n > (bytes_.size() - at_) / 5)
      throw InputError("an object of " + std::to_string(n) + " members in a shorter payload");
    json out = tag == kObject ? json::object() : json::array();
    if (tag == kFloatColumn) {
      const std::byte* p = take(std::uint64_t{n} * 8);
      for (std::uint32_t i = 0; i < n; ++i) out.push_back(finite(load<double>(p + 8 * i)));
    } else if (tag == kTripleColumns) {
      if (depth + 1 >= max_depth_)
        throw InputError("the record is nested deeper than " + std::to_string(max_depth_) + " levels");
      const std::byte* p = take(std::uint64_t{n} * 24);
      for (std::uint32_t i = 0; i < n; ++i)
        out.push_back({finite(load<double>(p + 8 * i)), finite(load<double>(p + 8 * (n + std::uint64_t{i}))),
                       finite(load<double>(p + 8 * (2 * std::uint64_t{n} + i)))});
    } else if (tag == kArray) {
      for (std::uint32_t i = 0; i < n; ++i) out.push_back(value(depth + 1));
    } else {
      for (std::uint32_t i = 0; i < n; ++i) {
        std::string key = text(read<std::uint32_t>(), "a key");
        if (out.contains(key)) throw InputError("field \"" + key + "\" appears twice");
        out[key] = value(depth + 1);
      }
    }
    return out;
  }

  void finish() const {
    if (at_ != bytes_.size())
      throw InputError(std::to_string(bytes_.size() - at_) + " bytes after the record's value tree");
  }

 private:
  const std::byte* take(std::uint64_t n) {
    if (n > bytes_.size() - at_)
      throw InputError("the value tree ends early (" + std::to_string(bytes_.size()) + " bytes)");
    const std::byte* p = bytes_.data() + at_;
    at_ += static_cast<std::size_t>(n);
    return p;
  }
  template <class T>
  T read() {
    return load<T>(take(sizeof(T)));
  }
  /// What JSON can hold: finite numbers, UTF-8 text.
  static double finite(double v) {
    if (!std::isfinite(v)) throw InputError("a NaN or infinite number, which a JSON record cannot hold");
    return v;
  }
  std::string text(std::uint32_t n, const char* what) {
    std::string s(reinterpret_cast<const char*>(take(n)), n);
    if (!valid_utf8(s)) throw InputError(std::string(what) + " that is not valid UTF-8");
    return s;
  }

  std::span<const std::byte> bytes_;
  int max_depth_;
  std::size_t at_ = 0;
};

}  // namespace

void encode_value_tree(const json& value, std::string& payload) {
  payload.clear();
  encode(value, payload);
}

void encode_value_tree(std::string_view json_line, int max_depth, std::string& payload) {
  encode_value_tree(json_fields::parse_record(json_line, max_depth, "the format"), payload);
}

json decode_value_tree(std::span<const std::byte> payload, int max_depth) {
  Decoder decoder(payload, max_depth);
  json value = decoder.value(0);
  decoder.finish();
  return value;
}

}  // namespace contactfuse::cfl
