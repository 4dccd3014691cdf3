// The `generate` and `run` jobs over streams: a sensor log in (docs/sensor_log.md), hypothesis clouds
// (generate) or fused frames (run) out, one message per bad record on the error stream. The CLI is a
// thin layer over this; tests drive it on strings.
//
// Records with the same "t" form one sensor frame. When a later time arrives (or the input ends) the
// frame goes to the GeneratorSet; its clouds are written in the `fuse` input format, or, with an
// Integrator, fused and every frame the integrator emits written in the `fuse` output format. So
// `run LOG` writes exactly what `generate LOG | fuse -` does with the same integrator settings.
// Joint values and the hand flags persist from frame to frame; the other inputs belong to one frame.
// A generator's source is declared (a {"sources": [...]} record) before its first cloud, and
// detached ({"t", "source", "detach": true}) once it has been silent for detach_after_s.
//
// Thread-safety: one call per GeneratorSet and Integrator at a time.
#pragma once

#include <atomic>
#include <cstddef>
#include <iosfwd>
#include <functional>
#include <optional>
#include <string>

#include "contactfuse/generators/generator_set.hpp"
#include "contactfuse/core/integrator.hpp"
#include "contactfuse/ros/bag_topics.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/streams/fuse_stream.hpp"  // kDefaultMaxRecordBytes

namespace contactfuse {

struct GenerateStats {
  std::size_t records = 0;  ///< non-blank lines read
  std::size_t rejected = 0;  ///< records skipped for a reason printed on the error stream
  std::size_t sensor_frames = 0;  ///< distinct times handed to the generators
  std::size_t clouds = 0;  ///< clouds generated
  std::size_t failures = 0;  ///< generator runs that could not use their input (printed)
  std::size_t frames = 0;  ///< run: frames written
  /// run: frames over CondensationConfig::max_contacts, and the contacts they left out.
  std::size_t frames_dropping_contacts = 0, contacts_dropped = 0;
  std::size_t pending_clouds = 0;  ///< run: clouds after the last frame that completed none
  std::size_t dropped_points = 0;  ///< points of PCD files without depth (NaN: an organised cloud's holes)
  bool write_failed = false;  ///< the output stream failed; reading stopped there
  bool sink_failed = false;  ///< run: on_frame threw (reported); reading stopped there
  bool interrupted = false;  ///< options.stop was set: reading stopped there, the open frame dropped
  bool damaged = false;  ///< a .cfl log ended at damage (reported on the error stream)
};

struct GenerateStreamOptions {
  std::size_t max_record_bytes = kDefaultMaxRecordBytes;  ///< longer lines are rejected unparsed
  std::string base_dir;  ///< relative "pcd" and "mesh" paths start here (the log's folder)
  /// A source that has delivered nothing for longer than this is detached, so frames stop waiting for
  /// a sensor that went quiet (its entries have expired by then if this is the integrator's timeout).
  double detach_after_s = 1.0;
  /// How generate writes its clouds (JSON Lines, or a .cfl log); run writes frames, always JSON Lines.
  LogFormat output_format = LogFormat::kJsonl;
  int zstd_level = 0;  ///< .cfl output: 0 stores every chunk, 1–19 compresses where it saves bytes
  /// A ROS bag's topics → sensors (docs/ros.md); a bag without one is refused.
  std::optional<BagTopicMap> bag_topics;
  /// run: called with every frame written, after it is written (e.g. to replay it in RViz, ros_bag.hpp).
  /// What it throws ends the run as an output failure.
  std::function<void(const Frame& frame, const Integrator& integrator)> on_frame;
  /// When set (a signal handler may set it: it is lock-free), reading stops before the next record
  /// and stats.interrupted says so; the frame being gathered is not generated.
  const std::atomic<bool>* stop = nullptr;
};

/// `integrator` null: generate (write clouds); otherwise run (fuse, write frames).
[[nodiscard]] GenerateStats generate_stream(std::istream& in, const std::string& input_name, std::ostream& out,
                                            std::ostream& err, const SensorModel& sensors, GeneratorSet& generators,
                                            Integrator* integrator, const GenerateStreamOptions& options = {});

/// The same over a sensor log in any format (log_input.hpp), with fuse_log's conventions for a .cfl
/// log (chunk numbers in messages, damage reported last and in stats.damaged); a ROS bag's mapped
/// messages are its records, numbered in bag-time order (options.bag_topics). Throws InputError for a
/// .cfl hypothesis-cloud log, a bag without a topic map, or a bag that cannot be read.
[[nodiscard]] GenerateStats generate_log(LogInput& log, std::ostream& out, std::ostream& err,
                                         const SensorModel& sensors, GeneratorSet& generators, Integrator* integrator,
                                         const GenerateStreamOptions& options = {});

}  // namespace contactfuse
