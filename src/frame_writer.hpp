// The `fuse` output format: one JSON object a line per frame (documented in docs/formats.md).
//
//   {"t":0.25,"contacts":[{"position":[x,y,z],"sigma":s,"mass":m,"likelihood":l,"voxels":n,
//                          "sources":["…"],"force":[fx,fy,fz]}]}        force only when known
//
// Numbers are the shortest text that parses back to the same double. Thread-safety: pure function.
#pragma once

#include <string>

#include "contactfuse/types.hpp"

namespace contactfuse {

/// Appends the frame as one JSON line, newline included.
void append_frame_json(std::string& out, const Frame& frame);

}  // namespace contactfuse
