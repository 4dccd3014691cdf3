// The `fuse` output format: one JSON object a line per frame (documented in docs/formats.md).
//
//   {"t":0.25,"contacts":[{"position":[x,y,z],"sigma":s,"mass":m,"likelihood":l,"voxels":n,
//                          "sources":["…"],"force":[fx,fy,fz],"id":n}],  force only when known,
//    "events":[{"event":"started","id":n,"position":[x,y,z],"likelihood":l,"sources":["…"]}]}
//                                                                       id and events when tracked
//
// and the `fuse` input format, for clouds that generators wrote (`contactfuse generate`):
//
//   {"t":0.25,"source":"tactile","type":"regular","points":[[x,y,z],…],"likelihood":[p,…] or p,
//    "force":[[fx,fy,fz],…]}                                            force only when the cloud has it
//
// Numbers are the shortest text that parses back to the same double. Thread-safety: pure functions.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "contactfuse/core/types.hpp"

namespace contactfuse {

/// Appends the frame as one JSON line, newline included; with_events adds its "events" (tracked
/// contacts also carry their "id", whenever it is set).
void append_frame_json(std::string& out, const Frame& frame, bool with_events = false);

/// Appends the cloud as one `fuse` input record, newline included. A likelihood shared by every point
/// (bit for bit) is written once. Numbers are exact (append_log_number): the record reads back to the
/// same doubles. Every value must be finite (JSON has no NaN): the caller checks.
void append_cloud_json(std::string& out, const HypothesisCloudView& cloud);
/// {"sources":[...]} and {"t":T,"source":S,"detach":true}, newline included.
void append_sources_json(std::string& out, const std::vector<std::string>& sources);
void append_detach_json(std::string& out, std::string_view source, double t_s);

}  // namespace contactfuse
