// The records of a .cfl log, encoded into chunk payloads and decoded from them (layouts in
// cfl_format.hpp and docs/formats.md). A decoded cloud is a view: its columns are spans into the
// payload (the reader's chunk buffer, for a stored chunk), handed to the integrator without a copy.
//
// Sensor records are value trees (cfl_value.hpp): any JSON record, with its number arrays and
// [x, y, z] arrays stored as f64 columns, decoded back to the same JSON values.
// Thread-safety: pure functions.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "contactfuse/core/types.hpp"
#include "io/cfl_reader.hpp"
#include "io/fuse_log.hpp"

namespace contactfuse::cfl {

void encode_sources(const std::vector<std::string>& names, std::string& payload);
void encode_cloud(const HypothesisCloudView& cloud, std::string& payload);
void encode_detach(std::string_view source, double t_s, std::string& payload);

/// A `fuse` record read in place from a chunk of a hypothesis-cloud log: the cloud's spans point
/// into the chunk. Throws InputError when the payload does not hold a whole record of its kind, or the kind is not
/// one of a hypothesis-cloud log. The view is valid while the chunk's payload is.
void decode_fuse_chunk(const Chunk& chunk, FuseRecordView& out);

}  // namespace contactfuse::cfl
