// contactfuse — the robot's sensors, from a YAML file beside the URDF (data/robot/sensors.yml):
//
//   force_torque: {link: ft_sensor_link}                         the wrench's frame
//                 [hand_mass_kg: 1.2, hand_com: [x, y, z]]       optional: subtract the hand's weight
//   tactile_pads: [{id, link, xyz, rpy, rows, cols, pitch}]       taxel grids on link surfaces
//   depth_camera: {link, xyz, rpy, width, height, fx, fy, cx, cy}  pin-hole, optical frame z forward;
//                                                                  on the root link it is a world pose
//   compliant_joints: [joint, …]                                  watched by the finger-pose generator
//
// Links and joints are checked against the RobotModel; errors are ModelError naming the file and line.
// Thread-safety: immutable once loaded.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "contactfuse/model/robot_model.hpp"

namespace contactfuse {

struct TactilePad {
  /// Limits on the grid, checked when sensors.yml is read: rows · cols and every taxel index fit an int
  /// (a 65536 × 65536 pad overflowed), and a record of all its values stays a few MB.
  static constexpr int kMaxSide = 4096, kMaxTaxels = 1 << 20;
  std::string id;
  int link = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< pad frame in the link frame
  int rows = 0, cols = 0;
  double pitch_m = 0.0;
  /// rows and cols in [1, kMaxSide] and rows · cols ≤ kMaxTaxels.
  [[nodiscard]] bool within_limits() const {
    return rows >= 1 && cols >= 1 && rows <= kMaxSide && cols <= kMaxSide &&
           static_cast<long long>(rows) * cols <= kMaxTaxels;
  }
  /// Taxel (i, j) in the link frame: the grid is centred on the pad origin, in its x-y plane.
  [[nodiscard]] Eigen::Vector3d taxel_in_link(int i, int j) const;
};

struct DepthCamera {
  /// Limits checked when sensors.yml is read. A full image costs the simulated camera (sim/) about
  /// 200 bytes a pixel in rays and hits: 2^23 pixels (a 3840 × 2160 sensor fits) is ≈ 1.7 GB.
  static constexpr int kMaxSide = 16384, kMaxPixels = 1 << 23;
  int link = -1;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< optical frame in the link frame (xyz, rpy)
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;  ///< pixels
  /// width and height in [1, kMaxSide], width · height ≤ kMaxPixels.
  [[nodiscard]] bool within_limits() const {
    return width >= 1 && height >= 1 && width <= kMaxSide && height <= kMaxSide &&
           static_cast<long long>(width) * height <= kMaxPixels;
  }
};

struct SensorModel {
  int force_torque_link = -1;  ///< −1 when the robot has no wrist sensor
  /// Optional gravity correction (`force_torque: {hand_mass_kg, hand_com}`): when set, the logged wrench
  /// still holds the weight of the hand below the sensor (zeroed unloaded, not at a pose) and the
  /// force-torque generator subtracts it, m·g at the centre of mass `hand_com_m` (sensor frame), g
  /// 9.81 m/s² along the root frame's −z. Unset: the wrench is taken as gravity-compensated.
  std::optional<double> hand_mass_kg;
  Eigen::Vector3d hand_com_m = Eigen::Vector3d::Zero();
  std::vector<TactilePad> pads;
  std::optional<DepthCamera> camera;
  std::vector<int> compliant_joints;  ///< indices into RobotModel::joints()

  [[nodiscard]] static SensorModel from_yaml_file(const std::string& path, const RobotModel& robot);
};

/// A robot folder as the generators use it: DIR/robot.urdf, DIR/spheres.yml (the sphere model, required)
/// and DIR/sensors.yml (optional: no sensors without it).
struct RobotDescription {
  RobotModel robot;
  SensorModel sensors;
  SphereLoadReport spheres;  ///< what the sphere model left out (warnings to show the user)
};

/// DIR/robot.urdf, DIR/spheres.yml and DIR/sensors.yml (optional). Throws ModelError naming the file
/// that is missing or wrong.
[[nodiscard]] RobotDescription load_robot_description(const std::string& dir, const SphereLoadOptions& options = {});

/// R = Rz(yaw)·Ry(pitch)·Rx(roll), the URDF convention.
[[nodiscard]] Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw);

}  // namespace contactfuse
