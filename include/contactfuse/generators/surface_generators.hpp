// contactfuse — generators that place hypotheses on the robot's own surface:
//
//   MotionEstimationGenerator  support, §4.5.1: predict q(t+1) = q(t) + (q(t) − q(t−1)) (Eq. 4.12–4.13)
//                              and cover the predicted hand's surface with a constant likelihood (0.3);
//                              by default only its leading part, the surface that advances along its
//                              own outward normal by min_advance_m or more (where a new contact can be)
//   FingerPoseGenerator        regular, single-contact, §4.4.5: remember the compliant joints while the
//                              hand is not actuated; a deviation beyond a threshold puts hypotheses,
//                              1/n each, over that finger's surface; actuating the hand resets it
//   NullBoxGenerator           null, §4.2.1: boxes of the world where no contact can be, sampled at a
//                              spacing, as null clouds
//
// Surfaces are the union of the links' spheres (kernels/spheres), sampled about `spacing_m` apart.
// Lifetime: the RobotModel must outlive MotionEstimation and FingerPose (held by reference). Both are
// move-only; a moved-from one may only be assigned to or destroyed.
// Thread-safety: MotionEstimation and FingerPose keep the previous state, one stream per object;
// NullBoxGenerator is const.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/core/types.hpp"

namespace contactfuse {

struct MotionEstimationConfig {
  std::string source = "motion";  ///< the clouds' source id, non-empty
  double likelihood = 0.3;  ///< Eq. 4.3, in [0, 1]; the seed's value (§4.5.1)
  double spacing_m = 0.005;  ///< surface sample spacing [m], ≥ 1e-4; about one per 5 mm voxel
  std::vector<std::string> links;  ///< the links predicted (e.g. the hand); empty = all
  /// Not in the seed (false is the seed's method: the whole predicted surface). True: only surface
  /// points whose predicted displacement along their outward normal is ≥ min_advance_m, the side the
  /// robot moves into; a still hand predicts nothing. Measured on the touch experiment
  /// (docs/experiment.md): over the whole surface, 0.3 lifts every regular voxel of the hand above
  /// τ = 0.1 and widens contacts; on the leading surface it narrows them.
  bool leading_only = true;
  /// Finite, ≥ 0 [m per frame]: an advance below this is encoder noise, not motion (the experiment's
  /// encoders jitter the hand by ~0.2 mm; its slowest push is 4 mm a frame).
  double min_advance_m = 0.001;
  /// Joints held at their current value in the prediction. A compliant joint moves because something
  /// pushes it, not because the robot moves it into anything: extrapolating it would put support on
  /// the far side of a finger being pushed aside. Empty in a GeneratorSet = the sensor model's
  /// compliant joints (unknown names are ignored: a joint absent from the state is not predicted).
  std::vector<std::string> held_joints;

  /// Throws InputError naming the first bad field (links are checked against the robot by the
  /// generator's constructor, which calls this).
  void validate() const;
  friend bool operator==(const MotionEstimationConfig&, const MotionEstimationConfig&) = default;
};

class MotionEstimationGenerator {
 public:
  MotionEstimationGenerator(const RobotModel& robot, MotionEstimationConfig config = {});
  ~MotionEstimationGenerator();
  MotionEstimationGenerator(MotionEstimationGenerator&&) noexcept;
  MotionEstimationGenerator& operator=(MotionEstimationGenerator&&) noexcept;

  /// Needs two joint states; the first call returns an empty cloud.
  [[nodiscard]] HypothesisCloud generate(const JointValues& q, double t_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct FingerPoseConfig {
  std::string source = "finger_pose";  ///< the clouds' source id, non-empty
  /// Deviation of a compliant joint from its reference that means contact [rad], ≥ 0. First
  /// implementation's value, not yet tuned (the seed gives none).
  double threshold_rad = 0.05;
  double spacing_m = 0.003;  ///< finger surface sample spacing [m], ≥ 1e-4

  /// Throws InputError naming the first bad field. The generator's constructor calls it.
  void validate() const;
  friend bool operator==(const FingerPoseConfig&, const FingerPoseConfig&) = default;
};

class FingerPoseGenerator {
 public:
  /// compliant_joints: indices into robot.joints() (SensorModel::compliant_joints).
  FingerPoseGenerator(const RobotModel& robot, std::vector<int> compliant_joints, FingerPoseConfig config = {});
  ~FingerPoseGenerator();
  FingerPoseGenerator(FingerPoseGenerator&&) noexcept;
  FingerPoseGenerator& operator=(FingerPoseGenerator&&) noexcept;

  /// `actuated`: the hand is being commanded. While it is, the references follow the joints and
  /// nothing is generated; once it stops, deviations from the last values are contacts.
  [[nodiscard]] HypothesisCloud generate(const JointValues& q, bool actuated, double t_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct NullBox {
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero(), max_m = Eigen::Vector3d::Zero();  ///< corners [m], root frame
  friend bool operator==(const NullBox&, const NullBox&) = default;
};

struct NullBoxConfig {
  std::string source = "null_space";  ///< the clouds' source id, non-empty
  double spacing_m = 0.005;  ///< sample spacing [m], ≥ 1e-4 (as every surface spacing); one per 5 mm voxel

  /// Throws InputError naming the first bad field. null_box_cloud() calls it.
  void validate() const;
  friend bool operator==(const NullBoxConfig&, const NullBoxConfig&) = default;
};

/// The null boxes' samples together are at most this many (1e7 points: 320 MB as a cloud).
inline constexpr double kMaxNullBoxSamples = 1e7;
/// How many samples the boxes take at `spacing_m`. Throws InputError for a bad box (min above max, not
/// finite, over 1e4 samples an edge) or more than kMaxNullBoxSamples together.
[[nodiscard]] std::size_t null_box_samples(const std::vector<NullBox>& boxes, double spacing_m);

/// Regular grid samples of each box (likelihood 1: the type, not the value, is what vetoes). Throws
/// InputError for a bad config, a box with min above max or non-finite corners, or one that needs
/// more than 1e7 samples.
[[nodiscard]] HypothesisCloud null_box_cloud(const std::vector<NullBox>& boxes, double t_s,
                                             const NullBoxConfig& config = {});

}  // namespace contactfuse
