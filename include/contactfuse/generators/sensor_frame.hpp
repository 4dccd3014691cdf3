// contactfuse — what a frontend fills to drive the generators: a SensorFrame per time, for
// GeneratorSet::generate (generators/generator_set.hpp), made of the per-sensor readings below
// (TactileGenerator and RangeGenerator, used on their own, take theirs directly).
//
//   SensorFrame frame;
//   frame.t_s = 0.5;
//   frame.joints = latest;  frame.joints_updated = true;     every joint's latest value, not only the new ones
//   frame.wrench = Wrench{force_n, torque_nm};               the force-torque sensor link's frame
//   frame.tactile.push_back({"finger_1_tip", taxels});       rows × cols of the pad, row-major
//   GeneratedClouds out = generators.generate(frame);
//
// Units: s, m, rad, N, N·m; taxel values are in the pad's own units. Frames: the root frame is the
// robot's root link (its URDF); a wrench is in the frame of SensorModel::force_torque_link; camera
// points are in the depth camera's optical frame (SensorModel::camera: z forward, x right, y down); an
// object mesh is in the object's own frame.
// A SensorFrame has no history: the caller carries the robot's state (joints, hand flags) from frame to
// frame and puts each reading (wrench, tactile, points, object pose) in the frame of its time only, as
// the sensor log does (docs/sensor_log.md describes the same fields as records).
#pragma once

#include <cstddef>
#include <map>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace contactfuse {

/// Joint name (as in the URDF) → value: rad for revolute and continuous joints, m for prismatic ones.
using JointValues = std::map<std::string, double>;

/// What the environment exerts on the hand, as the wrist's force-torque sensor measures it. A contact
/// force f at point p (both in the sensor link's frame) reads as force_n = f, torque_nm = p × f.
struct Wrench {
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();  ///< [N], in the force-torque sensor link's frame
  Eigen::Vector3d torque_nm = Eigen::Vector3d::Zero();  ///< [N·m], about that frame's origin
};

/// One tactile pad's taxels at one time.
struct TactileReading {
  std::string pad;  ///< TactilePad::id of a pad of the SensorModel
  /// The pad's rows × cols taxels, row-major: taxel (i, j), at TactilePad::taxel_in_link(i, j), is
  /// values[i · cols + j]. Finite and ≥ 0, in the pad's units (those of TactileGeneratorConfig::noise_floor).
  std::vector<double> values;
};

/// The segmented object's points, structure-of-arrays [m]: point i is (x[i], y[i], z[i]), so the three
/// have one length. The frame is the holder's: SensorFrame::points_in_camera_frame says which;
/// RangeGenerator takes the root frame.
struct PointCloudSoA {
  std::vector<double> x, y, z;
  [[nodiscard]] std::size_t size() const { return x.size(); }
};

/// The object where perception puts it, for the simulator generator.
struct ObjectPose {
  /// OBJ file of the object, vertices in its own frame [m], opened as given (a relative path starts at
  /// the working directory). GeneratorSetConfig::simulator_mesh, when set, is used instead; with
  /// neither, the simulator fails on the frame.
  std::string mesh_path;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< object frame → root frame [m]
};

/// What the robot sensed at one time, and its state then. A generator runs on the frame when its input
/// is here (the table of generator_set.hpp); each optional reading is present only at its sensor's times.
struct SensorFrame {
  double t_s = 0.0;  ///< time of the readings [s]; every cloud generated from the frame carries it
  /// Every joint's latest value; a movable joint missing here counts as 0 (clamped into its limits),
  /// and GeneratedClouds::warnings says so once. Link poses (root frame) come from these.
  JointValues joints;
  bool joints_updated = false;  ///< a joint state arrived at this time: finger_pose and motion run
  /// When the newest joint state arrived [s] (−∞: none yet); frames without one hold it for
  /// GeneratorSetConfig::joints_hold_s.
  double joints_t_s = -std::numeric_limits<double>::infinity();
  /// The fingers are being moved by a command, or are actively applying force: while either holds, the
  /// finger-pose generator follows the joints and generates nothing.
  bool hand_commanded = false;
  bool hand_actuated = false;
  std::optional<Wrench> wrench;  ///< the force-torque reading (needs SensorModel::force_torque_link)
  std::vector<TactileReading> tactile;  ///< one reading per pad that reported; they share one maximum (Eq. 4.4)
  std::optional<PointCloudSoA> points;  ///< segmented object points [m] (needs SensorModel::camera)
  /// true: `points` are in the depth camera's optical frame, moved to the root frame by the camera's
  /// pose at `joints`; false: they are in the root frame.
  bool points_in_camera_frame = true;
  std::optional<ObjectPose> object;  ///< the perceived object pose
};

}  // namespace contactfuse
