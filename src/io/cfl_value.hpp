// Value trees: JSON records in binary, for the sensor records of a .cfl log. Lossless: a record
// decodes to the same JSON values it was encoded from (integers stay integers, every double bit for
// bit, strings byte for byte); object members come back in key order. Arrays of floating-point
// numbers and arrays of [x, y, z] float triples are stored as f64 columns, the rest as tagged values
// (docs/formats.md, "Value trees").
// Thread-safety: pure functions.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace contactfuse::cfl {

/// Parses one JSON Lines record (with the text logs' checks: json_fields::parse_record, nesting
/// at most `max_depth`) and encodes it into `payload`. Throws InputError.
void encode_value_tree(std::string_view json_line, int max_depth, std::string& payload);
void encode_value_tree(const nlohmann::json& value, std::string& payload);
/// Decodes a whole payload. Throws InputError for a payload that is not one value tree, or one
/// nested deeper than `max_depth`.
nlohmann::json decode_value_tree(std::span<const std::byte> payload, int max_depth);

}  // namespace contactfuse::cfl
