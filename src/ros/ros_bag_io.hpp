// ROS 1 bags through the rosbag C++ API, behind an interface of plain types: the ROS message headers
// are C++17 only, so ros_bag_io.cpp is the one file compiled as C++17 and nothing else includes ROS.
// Built when CMake finds librosbag-dev (CONTACTFUSE_WITH_ROS); otherwise ros_bag_unavailable.cpp
// throws InputError saying so.
//
//   rosbag_io::SensorReader in(path, topics);     opens, checks each mapped topic's message type
//   rosbag_io::Message m; while (in.next(m)) …    the mapped messages as sensor-log records, in t order
//   rosbag_io::FrameWriter out(path); out.write(t, root, spheres, voxels); out.close();
//
// Errors: InputError (a bag that cannot be read, a topic of the wrong type), OutputError (writing).
// Thread-safety: one object, one thread at a time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "contactfuse/ros/bag_topics.hpp"

namespace contactfuse::rosbag_io {

/// One mapped message of a bag, made a sensor-log record.
struct Message {
  enum class Kind { kRecord, kPoints, kRejected };
  Kind kind = Kind::kRecord;
  std::string record;  ///< kRecord: the sensor-log record, one JSON object (docs/sensor_log.md)
  std::string error;  ///< kRejected: why the message is not a record
  double t_s = 0.0;  ///< the record's t
  std::uint64_t number = 0;  ///< 1-based place among the mapped messages, in bag-time order
  std::string topic;
  /// kPoints: finite points (a record too large to go through JSON text cheaply), in the mapped frame.
  std::vector<double> x, y, z;
  bool camera_frame = true;
  std::size_t dropped_points = 0;  ///< kPoints: points with a NaN or infinite coordinate, left out
};

class SensorReader {
 public:
  /// Throws InputError naming the bag when it cannot be opened or indexed, or when a mapped topic's
  /// messages are not of the type its sensor reads.
  SensorReader(const std::string& path, const BagTopicMap& topics);
  ~SensorReader();
  SensorReader(const SensorReader&) = delete;
  SensorReader& operator=(const SensorReader&) = delete;

  /// The next message in t order; false at the end. A message whose t is more than reorder_s before
  /// a later-read one's comes out late (and the sensor-log rule rejects it as time going backwards).
  bool next(Message& out);
  /// Set when reading stopped at a damaged chunk: what rosbag said, after which message.
  [[nodiscard]] const std::string& damage() const;
  /// Said once at open: topics of the bag that the map does not read (with their message counts),
  /// mapped topics the bag does not have.
  [[nodiscard]] const std::vector<std::string>& notes() const;
  /// How many warnings rosbag logged at open (among the notes): each an index entry it will not load,
  /// such as a message at bag time 0, counted as a rejected record.
  [[nodiscard]] std::size_t rosbag_refusals() const;
  /// What rosbag itself logged while messages were read (when it did not stop the reading).
  [[nodiscard]] const std::vector<std::string>& late_notes() const;
  [[nodiscard]] std::size_t late_uncounted() const;  ///< rosbag's words beyond the late notes kept

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A contact as an RViz sphere marker.
struct MarkerSphere {
  double x = 0, y = 0, z = 0;  ///< [m], root frame
  double diameter_m = 0;
  float r = 0, g = 0, b = 0, a = 1;
  std::int32_t id = 0;
};

class FrameWriter {
 public:
  /// Creates the bag at `path` (replacing it); messages name it `name` (the file it will become).
  /// Throws OutputError.
  FrameWriter(const std::string& path, const std::string& name);
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  /// One frame at t_s ≥ 0: a visualization_msgs/MarkerArray on /contactfuse/contacts (a DELETEALL
  /// marker, then one sphere per contact) and a sensor_msgs/PointCloud2 on /contactfuse/hypotheses
  /// with float32 fields x, y, z, likelihood, candidate (`voxels`: those five per voxel).
  void write(double t_s, const std::string& frame_id, const std::vector<MarkerSphere>& contacts,
             const std::vector<float>& voxels);
  void close();  ///< finishes the index; throws OutputError

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace contactfuse::rosbag_io
