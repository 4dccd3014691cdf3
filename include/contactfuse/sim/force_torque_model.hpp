// contactfuse — the simulated wrist force-torque sensor (issue 9, design §3).
//
//   ForceTorqueModel ft(robot, sensors.force_torque_link, {}, run_seed);   draws the run's gravity-model error
//   ft.start_touch(NoiseStream(run_seed, stream_key("box", 3, "force_torque")), home_poses);  bias, tare
//   Wrench w = ft.measure(contacts, poses);                                 one frame's reading
//
// Reading = the contacts' wrench + gravity-compensation residual + bias + drift + white noise, in the
// sensor link's frame (docs/sensor_log.md's convention: f, and (p − o) × f about the sensor origin o, the
// system the force-torque generator inverts, seed Eq. 4.8). Only contacts on links below the sensor
// load it; a contact on the arm goes to the base through the arm's joints.
// Gravity compensation: the controller subtracts the hand's weight as it believes it to be (mass and
// CoM with an error drawn once per run, since the URDF has no inertials and the hand model is the same
// all run), after a tare at a home pose; what remains is e(R) − e(R_home), e the weight's wrench error:
// zero at home, growing as the hand turns (a few tenths of a newton for the defaults).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/sim/sensor_models.hpp"

namespace contactfuse {

/// Defaults: an ATI Mini45 class sensor (resolution 1/16 N and 1/752 N·m; noise of one count) and the
/// shipped hand's weight as design §3 sets it.
struct ForceTorqueModelConfig {
  double force_sigma_n = 0.05;  ///< ≥ 0, white noise per axis per reading (Mini45: 1/16 N counts)
  double torque_sigma_nm = 0.002;  ///< ≥ 0, per axis (Mini45: 1/752 N·m counts)
  double bias_force_sigma_n = 0.10;  ///< ≥ 0, per axis per touch: the tare residual (two counts)
  double bias_torque_sigma_nm = 0.004;  ///< ≥ 0, per axis per touch
  double drift_force_sigma_n = 0.005;  ///< ≥ 0, random-walk step per axis per reading (thermal drift)
  double drift_torque_sigma_nm = 0.0002;  ///< ≥ 0, the same ratio to the torque noise as for force
  double hand_mass_kg = 1.2;  ///< ≥ 0, the hand below the sensor (a three-finger hand of that class)
  Eigen::Vector3d hand_com_m{0.0, 0.0, 0.09};  ///< the hand's centre of mass, sensor frame [m]
  double mass_error_fraction = 0.02;  ///< ≥ 0, σ of the compensation's relative mass error (per run)
  double com_error_sigma_m = 0.003;  ///< ≥ 0, σ of its CoM error per axis (per run)
  double gravity_mps2 = 9.81;  ///< ≥ 0, along −z of the root frame (the table is z = const)
  double noise_scale =
      1.0;  ///< ≥ 0, multiplies every σ above, the compensation's errors too (not hand_mass_kg, hand_com_m)

  void validate() const;  ///< throws InputError naming the first bad field
  friend bool operator==(const ForceTorqueModelConfig&, const ForceTorqueModelConfig&) = default;
};

class ForceTorqueModel {
 public:
  /// Throws ModelError when sensor_link is not a link of the robot, InputError for a bad config. The
  /// compensation's mass and CoM errors are drawn from (run_seed, "force_torque/compensation").
  ForceTorqueModel(const RobotModel& robot, int sensor_link, ForceTorqueModelConfig config, std::uint64_t run_seed);

  /// Starts a touch: its bias from `noise` (which then feeds the touch's readings), zero drift, and a
  /// tare at `tare_poses` (the home pose: the residual is zero there).
  void start_touch(NoiseStream noise, const LinkPoses& tare_poses);

  /// One reading. Contacts on links not below the sensor are ignored. Advances the drift and the stream.
  [[nodiscard]] Wrench measure(std::span<const ContactForce> contacts, const LinkPoses& poses);

  /// The exact wrench of the contacts below the sensor, sensor frame: what measure() reads with noise off.
  [[nodiscard]] Wrench contact_wrench(std::span<const ContactForce> contacts, const LinkPoses& poses) const;
  /// The gravity-compensation residual at `poses`, e(R) − e(R_tare) (zero before start_touch's tare).
  [[nodiscard]] Wrench gravity_residual(const LinkPoses& poses) const;
  [[nodiscard]] const Wrench& bias() const { return bias_; }  ///< this touch's bias
  [[nodiscard]] double estimated_mass_kg() const { return mass_estimate_kg_; }
  [[nodiscard]] const Eigen::Vector3d& estimated_com_m() const { return com_estimate_m_; }

 private:
  [[nodiscard]] Wrench weight_error(const LinkPoses& poses) const;  // e(R)
  const Eigen::Isometry3d& sensor_pose(const LinkPoses& poses) const;

  std::vector<char> below_;  // per link: carried by the sensor
  int sensor_link_;
  ForceTorqueModelConfig config_;
  double mass_estimate_kg_ = 0;
  Eigen::Vector3d com_estimate_m_ = Eigen::Vector3d::Zero();
  Wrench tare_, bias_, drift_;
  NoiseStream noise_;
};

}  // namespace contactfuse
