// contactfuse — inverse kinematics for simulated touches: damped least squares on the robot model's
// own forward kinematics, so a simulated hand is exactly where the generators will place it.
//
//   const auto chain = arm_chain(robot, "palm_link");       movable joints from the root, root first
//   solve_ik(robot, chain, "palm_link", target, q);          q moves so that the link reaches target
//   frame_of(x, z, origin)                                   a pose from its x and z axes
//
// The solver (descend_ik) takes damped steps Δq = Jᵀ (J Jᵀ + λ I)⁻¹ e on the 6-vector e of position
// error and rotation vector, with a forward-difference Jacobian, each joint clamped to its limits.
// solve_ik() tries the current q first (warm start from the last tick), then a fixed grid of
// postures. Deterministic; thread-safety: pure functions of their arguments.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/model/robot_model.hpp"

namespace contactfuse {

struct IkConfig {
  double difference_step_rad = 1e-7;  ///< forward-difference step of the Jacobian
  double damping = 1e-4;  ///< λ of the damped least squares
  double max_step_rad = 0.1;  ///< each joint moves at most this much an iteration
  int max_iterations = 1000;
  double tolerance = 1e-10;  ///< |e| (metres and radians) at which the target counts as reached
  friend bool operator==(const IkConfig&, const IkConfig&) = default;
};

/// The movable joints on the path from the root to `link`, root first; a <mimic> follower is left out
/// (its value follows its leader's, so it is no variable of the solve). Throws ModelError for an
/// unknown link.
[[nodiscard]] std::vector<std::string> arm_chain(const RobotModel& robot, const std::string& link);

/// Damped least squares from q over the chain's joints; true when `link` reached `target` (position
/// and orientation) within the tolerance. q keeps the last iterate either way.
[[nodiscard]] bool descend_ik(const RobotModel& robot, const std::vector<std::string>& chain, const std::string& link,
                              const Eigen::Isometry3d& target, JointValues& q, const IkConfig& config = {});

/// descend_ik from q, else from a grid of postures (the chain's 2nd, 4th and 6th joints over a few
/// values, the others 0); sets q to the first solution. Throws ModelError naming the link and target
/// when none reaches it.
void solve_ik(const RobotModel& robot, const std::vector<std::string>& chain, const std::string& link,
              const Eigen::Isometry3d& target, JointValues& q, const IkConfig& config = {});

/// The pose with axes x, z (and y = z × x) at origin; x and z must be orthonormal.
[[nodiscard]] Eigen::Isometry3d frame_of(const Eigen::Vector3d& x, const Eigen::Vector3d& z,
                                         const Eigen::Vector3d& origin);

}  // namespace contactfuse
