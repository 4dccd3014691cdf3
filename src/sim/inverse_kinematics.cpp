#include "contactfuse/sim/inverse_kinematics.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "util/text_format.hpp"

namespace contactfuse {

std::vector<std::string> arm_chain(const RobotModel& robot, const std::string& link) {
  int at = robot.link_index(link);
  if (at < 0) throw ModelError("inverse kinematics: no link '" + link + "'");
  std::vector<std::string> chain;
  for (int joint = robot.links()[static_cast<std::size_t>(at)].parent_joint; joint >= 0;
       joint = robot.links()[static_cast<std::size_t>(at)].parent_joint) {
    const RobotJoint& j = robot.joints()[static_cast<std::size_t>(joint)];
    if (j.type != JointType::kFixed && j.mimic_of < 0)
      chain.push_back(j.name);  // a mimic follower is not a free variable
    at = j.parent_link;
  }
  std::reverse(chain.begin(), chain.end());
  return chain;
}

bool descend_ik(const RobotModel& robot, const std::vector<std::string>& chain, const std::string& link,
                const Eigen::Isometry3d& target, JointValues& q, const IkConfig& config) {
  const int link_index = robot.link_index(link);
  if (link_index < 0) throw ModelError("inverse kinematics: no link '" + link + "'");
  const auto error = [&](const JointValues& values) {
    const Eigen::Isometry3d p = robot.link_pose(values, link_index);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = target.translation() - p.translation();
    const Eigen::AngleAxisd r(target.linear() * p.linear().transpose());
    e.tail<3>() = r.angle() * r.axis();
    return e;
  };
  const auto n = static_cast<Eigen::Index>(chain.size());
  std::vector<const RobotJoint*> joints;
  for (const std::string& name : chain) {
    const int j = robot.joint_index(name);
    if (j < 0) throw ModelError("inverse kinematics: no joint '" + name + "'");
    joints.push_back(&robot.joints()[static_cast<std::size_t>(j)]);
  }
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(6, n);
  for (int iteration = 0; iteration < config.max_iterations; ++iteration) {
    const Eigen::Matrix<double, 6, 1> e = error(q);
    if (e.norm() < config.tolerance) return true;
    for (Eigen::Index j = 0; j < n; ++j) {  // one joint moved at a time, then put back exactly
      double& value = q[chain[static_cast<std::size_t>(j)]];
      const double kept = value;
      value += config.difference_step_rad;
      jacobian.col(j) = (e - error(q)) / config.difference_step_rad;
      value = kept;
    }
    const Eigen::Matrix<double, 6, 6> damped =
        jacobian * jacobian.transpose() + config.damping * Eigen::Matrix<double, 6, 6>::Identity();
    const Eigen::VectorXd step = jacobian.transpose() * damped.ldlt().solve(e);
    for (Eigen::Index j = 0; j < n; ++j) {
      const RobotJoint& joint = *joints[static_cast<std::size_t>(j)];
      double& value = q[joint.name];
      value += std::clamp(step[j], -config.max_step_rad, config.max_step_rad);
      if (joint.limited) value = std::clamp(value, joint.lower, joint.upper);
    }
  }
  return false;
}

void solve_ik(const RobotModel& robot, const std::vector<std::string>& chain, const std::string& link,
              const Eigen::Isometry3d& target, JointValues& q, const IkConfig& config) {
  JointValues attempt = q;
  if (descend_ik(robot, chain, link, target, attempt, config)) return void(q = attempt);
  for (const double shoulder : {0.4, 0.8, 1.2, 1.6})
    for (const double elbow : {0.4, 0.8, 1.2, 1.6})
      for (const double wrist : {-1.0, -0.3, 0.3, 1.0, 1.6}) {
        attempt = q;
        const double seeds[3] = {shoulder, elbow, wrist};
        for (std::size_t j = 0; j < chain.size(); ++j) attempt[chain[j]] = j % 2 == 1 && j < 6 ? seeds[j / 2] : 0.0;
        if (descend_ik(robot, chain, link, target, attempt, config)) return void(q = attempt);
      }
  const Eigen::Vector3d p = target.translation();
  throw ModelError("inverse kinematics found no posture for " + link + " at (" + format_number(p.x()) + ", " +
                   format_number(p.y()) + ", " + format_number(p.z()) + ")");
}

Eigen::Isometry3d frame_of(const Eigen::Vector3d& x, const Eigen::Vector3d& z, const Eigen::Vector3d& origin) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x, t.linear().col(2) = z, t.linear().col(1) = z.cross(x);
  t.translation() = origin;
  return t;
}

}  // namespace contactfuse
