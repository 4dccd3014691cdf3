// The `fuse` input format: JSON Lines, one record a line (documented in docs/formats.md).
//
//   {"sources": ["tactile", "force_torque"]}                          header: declares active sources
//   {"t": 0.25, "source": "force_torque", "type": "regular", "points": [[x, y, z], …],
//    "likelihood": [p, …] | p, "force": [[fx, fy, fz], …]}            a hypothesis cloud
//   {"t": 0.30, "source": "tactile", "detach": true}                  unplugs a source
//
// parse_fuse_record() checks the record's shape (fields, types, lengths); the values themselves (NaN,
// ranges, time order) are checked by the integrator. Both throw InputError with a reason that names
// the field. Thread-safety: pure function.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "contactfuse/core/types.hpp"

namespace contactfuse {

struct FuseRecord {
  enum class Kind { kHeader, kCloud, kDetach };
  Kind kind = Kind::kCloud;
  std::vector<std::string> sources;  ///< header: the declared sources
  HypothesisCloud cloud;  ///< cloud; for detach only source and t_s are set
};

/// A record whose cloud is a view: of a FuseRecord's arrays, or of a .cfl chunk's columns in place.
struct FuseRecordView {
  FuseRecord::Kind kind = FuseRecord::Kind::kCloud;
  std::vector<std::string> sources;  ///< header
  HypothesisCloudView cloud;  ///< cloud; detach: source and t_s only
};

/// Parses one line (without its newline) into `out`. Throws InputError; `out` is then unspecified.
void parse_fuse_record(std::string_view line, FuseRecord& out);

}  // namespace contactfuse
