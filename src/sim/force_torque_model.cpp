#include "contactfuse/sim/force_torque_model.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "contactfuse/core/errors.hpp"

namespace contactfuse {
namespace {

void require_nonnegative(double value, const char* field) {
  if (!(std::isfinite(value) && value >= 0))
    throw InputError(std::string("force-torque model: ") + field + " must be finite and >= 0");
}

Eigen::Vector3d gaussian3(NoiseStream& noise, double sigma) {
  const double x = noise.gaussian(sigma), y = noise.gaussian(sigma);  // named: argument order is unspecified
  return {x, y, noise.gaussian(sigma)};
}

}  // namespace

void ForceTorqueModelConfig::validate() const {
  require_nonnegative(force_sigma_n, "force_sigma_n");
  require_nonnegative(torque_sigma_nm, "torque_sigma_nm");
  require_nonnegative(bias_force_sigma_n, "bias_force_sigma_n");
  require_nonnegative(bias_torque_sigma_nm, "bias_torque_sigma_nm");
  require_nonnegative(drift_force_sigma_n, "drift_force_sigma_n");
  require_nonnegative(drift_torque_sigma_nm, "drift_torque_sigma_nm");
  require_nonnegative(hand_mass_kg, "hand_mass_kg");
  if (!hand_com_m.allFinite()) throw InputError("force-torque model: hand_com_m must be finite");
  require_nonnegative(mass_error_fraction, "mass_error_fraction");
  require_nonnegative(com_error_sigma_m, "com_error_sigma_m");
  require_nonnegative(gravity_mps2, "gravity_mps2");
  require_nonnegative(noise_scale, "noise_scale");
}

ForceTorqueModel::ForceTorqueModel(const RobotModel& robot, int sensor_link, ForceTorqueModelConfig config,
                                   std::uint64_t run_seed)
    : sensor_link_(sensor_link), config_(std::move(config)), noise_(run_seed, "force_torque/unstarted") {
  config_.validate();
  if (sensor_link < 0 || static_cast<std::size_t>(sensor_link) >= robot.links().size())
    throw ModelError("force-torque model: the sensor link is not a link of the robot");
  below_.assign(robot.links().size(), 0);
  for (const std::string& name : robot.links_in_subtree(sensor_link))
    below_[static_cast<std::size_t>(robot.link_index(name))] = 1;
  // The compensation's model of the hand, wrong by a fixed amount for the whole run.
  NoiseStream compensation(run_seed, "force_torque/compensation");
  const double s = config_.noise_scale;
  mass_estimate_kg_ = config_.hand_mass_kg * (1.0 + compensation.gaussian(config_.mass_error_fraction * s));
  com_estimate_m_ = config_.hand_com_m + gaussian3(compensation, config_.com_error_sigma_m * s);
}

const Eigen::Isometry3d& ForceTorqueModel::sensor_pose(const LinkPoses& poses) const {
  if (poses.size() != below_.size()) throw InputError("force-torque model: link poses do not match the robot");
  return poses[static_cast<std::size_t>(sensor_link_)];
}

Wrench ForceTorqueModel::contact_wrench(std::span<const ContactForce> contacts, const LinkPoses& poses) const {
  const Eigen::Isometry3d& sensor = sensor_pose(poses);
  const Eigen::Matrix3d to_sensor = sensor.linear().transpose();
  Wrench w;
  for (const ContactForce& c : contacts) {
    if (c.contact.link < 0 || static_cast<std::size_t>(c.contact.link) >= below_.size())
      throw InputError("force-torque model: a contact's link is not a link of the robot");
    if (!below_[static_cast<std::size_t>(c.contact.link)]) continue;  // the arm carries it, not the sensor
    // Root frame: f and (p − o) × f about the sensor origin o (Eq. 4.8's d = p − o), then rotated.
    w.force_n += to_sensor * c.force_n;
    w.torque_nm += to_sensor * (c.contact.position_m - sensor.translation()).cross(c.force_n);
  }
  return w;
}

Wrench ForceTorqueModel::weight_error(const LinkPoses& poses) const {
  // The weight as the sensor feels it, m·g_s at c, minus what the compensation removes, m̂·g_s at ĉ.
  const Eigen::Vector3d g_sensor =
      sensor_pose(poses).linear().transpose() * Eigen::Vector3d(0, 0, -config_.gravity_mps2);
  const Eigen::Vector3d weight = config_.hand_mass_kg * g_sensor, believed = mass_estimate_kg_ * g_sensor;
  return {weight - believed, config_.hand_com_m.cross(weight) - com_estimate_m_.cross(believed)};
}

Wrench ForceTorqueModel::gravity_residual(const LinkPoses& poses) const {
  const Wrench e = weight_error(poses);
  return {e.force_n - tare_.force_n, e.torque_nm - tare_.torque_nm};
}

void ForceTorqueModel::start_touch(NoiseStream noise, const LinkPoses& tare_poses) {
  noise_ = noise;
  const double s = config_.noise_scale;
  bias_.force_n = gaussian3(noise_, config_.bias_force_sigma_n * s);
  bias_.torque_nm = gaussian3(noise_, config_.bias_torque_sigma_nm * s);
  drift_ = Wrench{};
  tare_ = weight_error(tare_poses);
}

Wrench ForceTorqueModel::measure(std::span<const ContactForce> contacts, const LinkPoses& poses) {
  const Wrench contact = contact_wrench(contacts, poses), residual = gravity_residual(poses);
  const double s = config_.noise_scale;
  drift_.force_n += gaussian3(noise_, config_.drift_force_sigma_n * s);
  drift_.torque_nm += gaussian3(noise_, config_.drift_torque_sigma_nm * s);
  const Eigen::Vector3d white_f = gaussian3(noise_, config_.force_sigma_n * s);
  const Eigen::Vector3d white_t = gaussian3(noise_, config_.torque_sigma_nm * s);
  return {contact.force_n + residual.force_n + bias_.force_n + drift_.force_n + white_f,
          contact.torque_nm + residual.torque_nm + bias_.torque_nm + drift_.torque_nm + white_t};
}

}  // namespace contactfuse
