// contactfuse — the robot model every generator shares: kinematic tree from URDF, forward
// kinematics, and the sphere model of seed Appendix B in the cuRobo YAML convention.
//
//   RobotModel robot = RobotModel::from_urdf_file("robot.urdf");   fixed, revolute, continuous, prismatic
//   robot.load_sphere_yaml("spheres.yml");      collision_spheres: {link: [{center: [x, y, z], radius: r}]},
//                                                or a cuRobo robot config (robot_cfg: kinematics: ...)
//   LinkPoses poses = robot.forward_kinematics({{"joint1", 0.3}}, &report);   root frame
//   robot.spheres_in_root(poses, {"palm", "finger_1"}, spheres);                SoA for kernels/spheres
//
// Errors: ModelError names the file and what is wrong; nothing is printed. Joint values outside the
// limits are clamped and reported; missing joints keep 0 (or the nearest limit) and are reported.
// Thread-safety: a loaded RobotModel is immutable; its const members may run concurrently.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "contactfuse/core/errors.hpp"

namespace contactfuse {

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };
/// "fixed", "revolute", "continuous", "prismatic" (the URDF names).
[[nodiscard]] const char* to_string(JointType type);

struct RobotJoint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1, child_link = -1;  ///< indices into RobotModel::links()
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< parent link frame → joint frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< unit, in the joint frame
  bool limited = false;  ///< revolute and prismatic: lower ≤ q ≤ upper
  double lower = 0.0, upper = 0.0;  ///< [rad] or [m]
  /// A URDF <mimic> joint follows another: q = mimic_multiplier · q[mimic_of] + mimic_offset (then
  /// its own limits); −1 when it moves on its own.
  int mimic_of = -1;
  double mimic_multiplier = 1.0, mimic_offset = 0.0;
};

struct RobotLink {
  std::string name;
  int parent_joint = -1;  ///< −1 for the root
  /// The URDF's first <collision> geometry of the link, for messages: "mesh FILENAME" (as written,
  /// package:// URIs included: meshes are not read), "box", "cylinder", "sphere"; "" when none.
  std::string collision;
};

struct LinkSphere {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();  ///< in the link frame
  double radius_m = 0.0;
};

/// Pose of every link in the root frame, indexed like RobotModel::links().
using LinkPoses = std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>;

/// Spheres in the root frame, structure-of-arrays (the layout kernels/spheres reads).
struct SphereCloud {
  std::vector<double> cx, cy, cz, r;
  std::vector<int> link;  ///< the link each sphere belongs to
  void clear() { cx.clear(), cy.clear(), cz.clear(), r.clear(), link.clear(); }
  [[nodiscard]] std::size_t size() const { return r.size(); }
};

/// How a sphere model's surprises are met.
struct SphereLoadOptions {
  /// A link the URDF does not have is an error. Off by default: sphere files are shared between
  /// variants of a robot (cuRobo's list a gripper's links), so such a link is left out with a warning.
  bool strict_links = false;
};

/// What loading a sphere model left out.
struct SphereLoadReport {
  std::vector<std::string> warnings;  ///< "FILE:LINE: ..." for links the URDF lacks, and the like
  std::size_t disabled_spheres = 0;  ///< radius < 0: cuRobo's disabled spheres, skipped
  std::size_t links_left_out = 0;  ///< links with spheres that collision_link_names does not list
};

class RobotModel {
 public:
  /// Limits of a sphere model, checked as it is read. Every generator measures its points against
  /// every sphere, and cuRobo's robots have tens to a few thousand; a sphere file's YAML tree takes
  /// about 100 bytes a byte of text (an 8 MiB file: ≈ 0.8 GB and 4 s to parse).
  static constexpr std::size_t kMaxSpheres = 100000;
  static constexpr std::uintmax_t kMaxSphereFileBytes = std::uintmax_t{8} << 20;

  [[nodiscard]] static RobotModel from_urdf_file(const std::string& path);
  [[nodiscard]] static RobotModel from_urdf_string(const std::string& xml,
                                                   const std::string& name_for_errors = "<urdf>");

  /// Reads a sphere model (docs/robot.md): `collision_spheres: {link: [{center, radius}]}` at the top,
  /// or cuRobo's robot config (`robot_cfg: kinematics: collision_spheres:`), where collision_spheres
  /// may name another YAML file (relative to this one) and `collision_link_names`, when given, picks
  /// the links whose spheres are used. A negative radius disables a sphere. Unknown keys are errors
  /// (in a cuRobo config only those of our two keys' values). Throws ModelError "FILE:LINE: ..."; on
  /// error the spheres are unchanged.
  SphereLoadReport load_sphere_yaml(const std::string& path, const SphereLoadOptions& options = {});

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const std::vector<RobotLink>& links() const { return links_; }
  [[nodiscard]] const std::vector<RobotJoint>& joints() const { return joints_; }  ///< parents before children
  [[nodiscard]] int link_index(const std::string& name) const;  ///< −1 when unknown
  [[nodiscard]] int joint_index(const std::string& name) const;  ///< −1 when unknown
  /// Names of `link` and every link below it (the links a joint above `link` moves), in index order.
  [[nodiscard]] std::vector<std::string> links_in_subtree(int link) const;
  /// Names of every link that moves when joint `joint` moves, in index order: the subtree below it and
  /// below each joint that mimics it (directly or through another mimic), so that a gripper's coupled
  /// finger moves with the one it follows. Empty for an index out of range.
  [[nodiscard]] std::vector<std::string> links_moved_by(int joint) const;
  [[nodiscard]] const std::vector<LinkSphere>& spheres(int link) const {
    return spheres_.at(static_cast<std::size_t>(link));
  }
  [[nodiscard]] std::size_t sphere_count() const;
  /// Replaces a link's spheres (e.g. a perturbed copy of the model, for a simulated robot whose surface
  /// differs from its model). Throws ModelError for a link out of range or a radius not finite and > 0.
  void set_spheres(int link, std::vector<LinkSphere> spheres);

  /// Link poses for the joint values given (name → rad or m). Unknown names, missing movable joints and
  /// values clamped to their limits are described in `report` when it is not null.
  [[nodiscard]] LinkPoses forward_kinematics(const std::map<std::string, double>& joint_values,
                                             std::vector<std::string>* report = nullptr) const;
  /// One link's pose of forward_kinematics(joint_values), bit for bit, from the joints on its path
  /// only (what inverse kinematics needs many times an iteration). Throws ModelError for a bad index.
  [[nodiscard]] Eigen::Isometry3d link_pose(const std::map<std::string, double>& joint_values, int link) const;

  /// Appends the spheres of the named links (all links when `links` is empty) in the root frame.
  /// Throws ModelError for an unknown link name.
  void spheres_in_root(const LinkPoses& poses, const std::vector<std::string>& links, SphereCloud& out) const;

 private:
  /// Every joint's value for `values`: defaults for missing ones, clamped to the limits, mimic
  /// followers from their leaders; what was not as given goes to `report`.
  [[nodiscard]] std::vector<double> joint_positions(const std::map<std::string, double>& values,
                                                    std::vector<std::string>* report) const;

  std::string name_, source_;
  std::vector<RobotLink> links_;
  std::vector<RobotJoint> joints_;
  std::unordered_map<std::string, int> link_by_name_, joint_by_name_;  // name → index: lookups stay O(1) on long chains
  std::vector<std::vector<LinkSphere>> spheres_;
  std::vector<int> mimic_order_;  // the mimic joints, each after the joint it follows
};

}  // namespace contactfuse
