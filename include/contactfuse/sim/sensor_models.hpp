// contactfuse — the simulated sensors of the touch experiment (issue 9, design §3), and what they share.
//
//   sim/force_torque_model.hpp   wrist wrench: summed contacts, noise, bias, drift, gravity-compensation residual
//   sim/tactile_model.hpp        pads: footprint on the pad's area, gain, saturation, baseline, spikes, dead taxels
//   sim/depth_camera_model.hpp   ray-cast depth with σ(z) = a·z², disparity steps, dropouts; segmentation
//   sim/sphere_mesh.hpp          the robot's spheres as meshes, for the camera's scene (the hand occludes)
//   here                         ContactForce (the models' input) and the joint encoders
//
// Conventions of every model: a config struct with in-class defaults (units in the names, the device
// class each comes from), validate() throwing InputError naming the field, operator==; noise from
// NoiseStream (sim/noise.hpp), one stream per sensor; `noise_scale` (the experiment's `--noise S`)
// multiplies every σ and every fault probability (clamped to [0, 1]); quantisation steps and
// segmentation thresholds are not noise and do not scale. With noise_scale 0 a model is exact.
// Thread-safety: configs are values; a model object is used from one thread at a time.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/sim/contact_truth.hpp"
#include "contactfuse/sim/noise.hpp"

namespace contactfuse {

/// A true contact and the force the object exerts on the robot there [N, root frame].
struct ContactForce {
  TrueContact contact;
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
};

/// Joint encoders: a bias per joint fixed for the run, plus white noise per reading. Defaults of
/// design §3: the arm's absolute encoders (17-bit class, 2π/2^17 = 0.05 mrad steps; calibration offset
/// 0.5 mrad) and the fingers' cheaper sensors (hall/potentiometer class, an order of magnitude worse,
/// still ≪ the finger-pose generator's 0.05 rad threshold).
struct EncoderModelConfig {
  double arm_bias_sigma_rad = 5e-4;  ///< ≥ 0, per joint per run
  double arm_noise_sigma_rad = 1e-4;  ///< ≥ 0, per reading
  double finger_bias_sigma_rad = 2e-3;  ///< ≥ 0
  double finger_noise_sigma_rad = 1e-3;  ///< ≥ 0
  /// Joints whose name starts with this are finger joints (the shipped hand's "finger_1_distal_joint"…);
  /// empty: every joint is an arm joint.
  std::string finger_prefix = "finger_";
  double noise_scale = 1.0;  ///< ≥ 0, multiplies every σ

  void validate() const;  ///< throws InputError naming the first bad field
  friend bool operator==(const EncoderModelConfig&, const EncoderModelConfig&) = default;
};

class EncoderModel {
 public:
  /// Throws InputError for a bad config. Each joint's bias is drawn from its own stream,
  /// (run_seed, key + "/bias/" + joint name): the same whatever the other joints are.
  EncoderModel(EncoderModelConfig config, std::uint64_t run_seed, std::string key);

  /// The readings of the true joint values: truth + bias + white noise (from `noise`, in name order).
  [[nodiscard]] JointValues measure(const JointValues& truth, NoiseStream& noise) const;
  [[nodiscard]] double bias_rad(const std::string& joint) const;  ///< this run's bias of a joint
  [[nodiscard]] bool is_finger(const std::string& joint) const;

 private:
  EncoderModelConfig config_;
  std::uint64_t run_seed_;
  std::string key_;
};

}  // namespace contactfuse
