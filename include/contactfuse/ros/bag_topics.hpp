// contactfuse — which topics of a ROS 1 bag feed which sensors of sensors.yml (docs/ros.md).
//
//   BagTopicMap topics = load_bag_topic_map("robot/topics.yml");     FILE:LINE errors (ConfigError)
//   generate / run / convert read a bag's mapped topics as sensor-log records (generate_stream.hpp)
//
// topics.yml:
//   joints: /joint_states                     sensor_msgs/JointState       → joints (name: position)
//   wrench: /wrist_ft/wrench                  geometry_msgs/WrenchStamped  → wrench [fx fy fz tx ty tz]
//   points: {topic: /object/points, frame: camera}   sensor_msgs/PointCloud2 → points (frame camera|root)
//   tactile:                                  std_msgs/Float32MultiArray   → tactile, row-major
//     finger_1_tip: /tactile/finger_1_tip        layout.dim gives [rows, cols], or:
//     finger_2_tip: {topic: /tactile/f2, rows: 8, cols: 3}
//   object_pose: {topic: /object/pose, mesh: objects/box.obj}   geometry_msgs/PoseStamped → object_pose
//   hand: {commanded: /hand/commanded, actuated: /hand/actuated} std_msgs/Bool → hand flags
//   stamps: header                            header (default) or bag: which time is a record's t
//   reorder_s: 0.5                            messages wait this long (bag time) to be put in stamp order
//
// This header is C++17 as well as C++20: the ROS message headers it meets are C++17 only.
// Thread-safety: plain data; load_bag_topic_map is a pure function of its file.
#pragma once

#include <string>
#include <vector>

namespace contactfuse {

struct BagTopicMap {
  std::string file;  ///< where the map was read, for messages ("" when built in code)
  std::string joints;  ///< sensor_msgs/JointState; "" = not read
  std::string wrench;  ///< geometry_msgs/WrenchStamped
  struct Points {
    std::string topic;  ///< sensor_msgs/PointCloud2 with float32 or float64 x, y, z
    bool camera_frame = true;  ///< true: the depth camera's optical frame; false: the robot's root frame
  } points;
  struct Tactile {
    std::string pad, topic;  ///< a pad of sensors.yml, and its std_msgs/Float32MultiArray topic
    int rows = 0, cols = 0;  ///< 0: taken from each message's layout.dim
  };
  std::vector<Tactile> tactile;
  struct ObjectPose {
    std::string topic;  ///< geometry_msgs/PoseStamped: the perceived object's pose in the root frame
    std::string mesh;  ///< its mesh (a relative path in the file starts at the file's folder); "" = none
  } object_pose;
  struct Hand {
    std::string commanded, actuated;  ///< std_msgs/Bool topics
  } hand;
  bool header_stamps = true;  ///< t from the message header's stamp (bag receipt time for unstamped types)
  double reorder_s = 0.5;  ///< [s] of bag time a message waits for earlier-stamped ones
};

/// Reads a topics.yml. Throws ConfigError "FILE:LINE: reason" for a missing or unreadable file,
/// malformed YAML, an unknown or repeated key, a wrong type, a topic not starting with '/', one topic
/// mapped twice, or reorder_s outside [0, 60].
[[nodiscard]] BagTopicMap load_bag_topic_map(const std::string& path);

/// True when `path` is a regular file that starts like a ROS 1 bag ("#ROSBAG V", then its version).
[[nodiscard]] bool is_ros_bag(const std::string& path);

/// False when this contactfuse was built without ROS (CONTACTFUSE_WITH_ROS=OFF, or librosbag-dev
/// missing): bags are then refused with a message saying so.
[[nodiscard]] bool ros_bags_supported();

}  // namespace contactfuse
