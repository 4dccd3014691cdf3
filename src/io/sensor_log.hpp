// The sensor log: what `contactfuse generate` and `run` read (documented in docs/sensor_log.md).
// JSON Lines, one record a line, in time order; every record has "t" [s] and "type":
//
//   {"t": 0.1, "type": "joints", "positions": {"arm_joint_1": 0.3, …}}          rad or m, by joint name
//   {"t": 0.1, "type": "hand", "commanded": false, "actuated": false}            finger flags
//   {"t": 0.1, "type": "wrench", "wrench": [fx, fy, fz, tx, ty, tz]}              N, N·m, sensor frame
//   {"t": 0.1, "type": "tactile", "pad": "finger_1_tip", "rows": 8, "cols": 3, "values": […]}
//   {"t": 0.1, "type": "points", "frame": "camera", "points": [[x, y, z], …]}      or "pcd": "file.pcd"
//   {"t": 0.1, "type": "object_pose", "mesh": "objects/box.obj", "position": [x, y, z],
//    "orientation": [qx, qy, qz, qw]}
//   {"t": 0, "type": "scene", "table": true, "table_height_m": 0.0, "table_half_size_m": 2.0,
//    "boxes": [{"min": [x, y, z], "max": [x, y, z]}]}                          the run config's scene, each field optional
//
// parse_sensor_record() checks a record's shape and its values against the robot and its sensors
// (known pad, its rows × cols, finite non-negative taxels, a unit quaternion); it throws InputError
// naming the field. Relative paths (pcd, mesh) are resolved against `base_dir`, the log's folder.
// Thread-safety: pure function (reading a PCD file is its only I/O).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "contactfuse/generators/generator_set.hpp"
#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/model/sensor_model.hpp"

namespace contactfuse {

struct SensorRecord {
  enum class Kind { kJoints, kHand, kWrench, kTactile, kPoints, kObjectPose, kScene };
  Kind kind = Kind::kJoints;
  double t_s = 0.0;
  JointValues joints;
  std::optional<bool> commanded, actuated;
  Wrench wrench;
  TactileReading tactile;
  PointCloudSoA points;
  std::size_t dropped_points = 0;  ///< a PCD's points without depth (NaN), left out of `points`
  bool points_in_camera_frame = true;
  ObjectPose object;
  SceneUpdate scene;
};

/// The record's name in messages: "joints", "hand", "wrench", "tactile", "points", "object_pose", "scene".
const char* to_string(SensorRecord::Kind kind);

void parse_sensor_record(std::string_view line, const SensorModel& sensors, const std::string& base_dir,
                         SensorRecord& out);
/// The same from a sensor-record chunk of a .cfl log (a value tree, io/cfl_value.hpp).
void parse_sensor_chunk(std::span<const std::byte> payload, const SensorModel& sensors, const std::string& base_dir,
                        SensorRecord& out);

/// `convert`: a JSON Lines record to a chunk's value tree (checked as JSON, not against a robot) and
/// back to compact JSON text. Both throw InputError.
void sensor_record_to_value_tree(std::string_view line, std::string& payload);
void sensor_value_tree_to_json(std::span<const std::byte> payload, std::string& line);

/// What a JSON Lines record is, by its top-level fields: a `fuse` record ("source" or "sources"), a
/// sensor record ("type" and neither of those), or neither. Throws InputError for malformed JSON.
enum class RecordFamily { kUnknown, kFuse, kSensor };
RecordFamily guess_record_family(std::string_view line);

}  // namespace contactfuse
