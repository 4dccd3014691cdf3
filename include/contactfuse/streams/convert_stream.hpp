// contactfuse — `convert`: a log from one format to the other (JSON Lines ↔ .cfl), losslessly, for
// hypothesis-cloud logs and sensor logs (docs/formats.md, "Binary logs"); a ROS bag to a sensor log
// in either (its mapped topics as records, docs/ros.md).
//
//   LogInput in = LogInput::open("clouds.jsonl");
//   ConvertStats s = convert_log(in, out, std::cerr, {.output_format = LogFormat::kCfl});
//
// Lossless: JSON Lines → .cfl → JSON Lines gives back every record with the same fields and every
// number bit for bit (a likelihood shared by all of a cloud's points may come back written once), and
// .cfl → JSON Lines → .cfl gives the same bytes. Records are checked as records (fields, types,
// lengths), not against a robot or the fusion rules. A bad record is reported as fuse_log reports it
// and left out; a damaged .cfl log is converted up to the damage.
// Thread-safety: one call per stream at a time.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <optional>

#include "contactfuse/ros/bag_topics.hpp"
#include "contactfuse/streams/log_input.hpp"

namespace contactfuse {

struct ConvertOptions {
  LogFormat output_format = LogFormat::kCfl;
  /// What a JSON Lines log holds; unset: told by each log's first record ("source" or "sources":
  /// clouds; "type": sensors). A .cfl log says it in its header.
  std::optional<LogContent> content;
  int zstd_level = 0;  ///< .cfl output: 0 stores every chunk; 1–19 compresses where it saves bytes
  /// A ROS bag input's topics → sensors (docs/ros.md): the bag becomes a sensor log.
  std::optional<BagTopicMap> bag_topics;
};

struct ConvertStats {
  std::size_t records = 0;  ///< records read (non-blank lines, or chunks)
  std::size_t rejected = 0;  ///< left out, each reported on the error stream
  std::optional<LogContent> content;  ///< what the log held (unset: no record told)
  bool write_failed = false;
  bool damaged = false;  ///< a .cfl input ended at damage (reported)
};

/// Throws InputError when zstd_level is outside [0, 19].
[[nodiscard]] ConvertStats convert_log(LogInput& in, std::ostream& out, std::ostream& err,
                                       const ConvertOptions& options);

}  // namespace contactfuse
