// Robot model: URDF through urdfdom, forward kinematics with Eigen, sphere model from cuRobo-style YAML.
#include "contactfuse/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <queue>
#include <sstream>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include "yaml_file.hpp"

namespace contactfuse {
namespace {

std::string read_file(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError("cannot open " + std::string(what) + " file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ModelError("cannot read " + std::string(what) + " file '" + path + "'");
  return text.str();
}

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z));
  t.rotate(Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z).normalized());
  return t;
}

std::string at_line(const std::string& file, const YAML::Node& node) {
  return file + ":" + std::to_string(node.Mark().line + 1) + ": ";
}

}  // namespace

std::vector<std::string> ReportOnce::filter(const std::vector<std::string>& report) {
  std::vector<std::string> fresh;
  for (const std::string& line : report) {
    if (std::find(seen_.begin(), seen_.end(), line) != seen_.end()) continue;
    seen_.push_back(line);
    fresh.push_back(line);
  }
  return fresh;
}

RobotModel RobotModel::from_urdf_file(const std::string& path) { return from_urdf_string(read_file(path, "URDF"), path); }

RobotModel RobotModel::from_urdf_string(const std::string& xml, const std::string& file) {
  // urdfdom reports through console_bridge on stderr; our error carries the message instead. The
  // level is process-wide, so it is put back for whoever else in the process logs through it.
  const console_bridge::LogLevel previous = console_bridge::getLogLevel();
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  urdf::ModelInterfaceSharedPtr urdf;
  try {
    urdf = urdf::parseURDF(xml);
  } catch (const std::exception& e) {  // some malformed values throw from inside urdfdom
    console_bridge::setLogLevel(previous);
    throw ModelError(file + ": not a valid URDF robot description (" + e.what() + ")");
  }
  console_bridge::setLogLevel(previous);
  if (!urdf) throw ModelError(file + ": not a valid URDF robot description");
  if (!urdf->getRoot()) throw ModelError(file + ": URDF has no root link");

  RobotModel model;
  model.name_ = urdf->getName();
  model.source_ = file;
  // Breadth-first from the root: joints come parents first, which is the order FK walks them.
  std::queue<urdf::LinkConstSharedPtr> todo;
  todo.push(urdf->getRoot());
  model.links_.push_back({urdf->getRoot()->name, -1});
  while (!todo.empty()) {
    const urdf::LinkConstSharedPtr link = todo.front();
    todo.pop();
    const int parent = model.link_index(link->name);
    for (const urdf::JointSharedPtr& j : link->child_joints) {
      RobotJoint joint;
      joint.name = j->name;
      switch (j->type) {
        case urdf::Joint::FIXED: joint.type = JointType::kFixed; break;
        case urdf::Joint::REVOLUTE: joint.type = JointType::kRevolute; break;
        case urdf::Joint::CONTINUOUS: joint.type = JointType::kContinuous; break;
        case urdf::Joint::PRISMATIC: joint.type = JointType::kPrismatic; break;
        default:
          throw ModelError(file + ": joint '" + j->name + "' is floating, planar or unknown; supported are fixed, "
                                  "revolute, continuous and prismatic");
      }
      joint.origin = to_isometry(j->parent_to_joint_origin_transform);
      const Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
      if (joint.type != JointType::kFixed) {
        if (!(axis.norm() > 0.0)) throw ModelError(file + ": joint '" + j->name + "' has a zero axis");
        joint.axis = axis.normalized();
      }
      if ((joint.type == JointType::kRevolute || joint.type == JointType::kPrismatic) && j->limits) {
        joint.limited = true;
        joint.lower = j->limits->lower;
        joint.upper = j->limits->upper;
        if (!(joint.lower <= joint.upper))
          throw ModelError(file + ": joint '" + j->name + "' has lower limit above upper limit");
      }
      joint.parent_link = parent;
      joint.child_link = static_cast<int>(model.links_.size());
      model.links_.push_back({j->child_link_name, static_cast<int>(model.joints_.size())});
      model.joints_.push_back(joint);
      const urdf::LinkConstSharedPtr child = urdf->getLink(j->child_link_name);
      if (!child) throw ModelError(file + ": joint '" + j->name + "' names unknown link '" + j->child_link_name + "'");
      todo.push(child);
    }
  }
  model.spheres_.resize(model.links_.size());
  return model;
}

void RobotModel::load_sphere_yaml(const std::string& path) {
  const YAML::Node root = load_yaml_file(path, "sphere model");
  if (!root.IsMap()) throw ModelError(path + ": expected a map with 'collision_spheres'");
  const YAML::Node spheres = root["collision_spheres"];
  if (!spheres || !spheres.IsMap()) throw ModelError(path + ": no 'collision_spheres' map of link names");
  std::vector<std::vector<LinkSphere>> loaded(links_.size());
  try {
    for (const auto& entry : spheres) {
      const std::string link = entry.first.as<std::string>();
      const int index = link_index(link);
      if (index < 0) throw ModelError(at_line(path, entry.first) + "link '" + link + "' is not in the URDF " + source_);
      if (!entry.second.IsSequence()) throw ModelError(at_line(path, entry.second) + "spheres of '" + link + "' must be a list");
      for (const YAML::Node& s : entry.second) {
        const YAML::Node c = s["center"], r = s["radius"];
        if (!c || !c.IsSequence() || c.size() != 3 || !r || !r.IsScalar())
          throw ModelError(at_line(path, s) + "a sphere needs center: [x, y, z] and radius: r");
        LinkSphere sphere;
        try {
          sphere.center_m = {c[0].as<double>(), c[1].as<double>(), c[2].as<double>()};
          sphere.radius_m = r.as<double>();
        } catch (const YAML::Exception&) {
          throw ModelError(at_line(path, s) + "sphere center and radius must be numbers");
        }
        if (!sphere.center_m.allFinite() || !(sphere.radius_m >= 0.0) || !std::isfinite(sphere.radius_m))
          throw ModelError(at_line(path, s) + "sphere center must be finite and radius finite and >= 0");
        loaded[static_cast<std::size_t>(index)].push_back(sphere);
      }
    }
  } catch (const YAML::Exception& e) {  // e.g. a link name that is not a scalar
    throw ModelError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  spheres_ = std::move(loaded);  // all or nothing
}

std::vector<std::string> RobotModel::links_in_subtree(int top) const {
  std::vector<std::string> out;
  for (std::size_t l = 0; l < links_.size(); ++l)
    for (int link = static_cast<int>(l); link >= 0;) {  // walk towards the root until top or the root
      if (link == top) {
        out.push_back(links_[l].name);
        break;
      }
      const int joint = links_[static_cast<std::size_t>(link)].parent_joint;
      link = joint < 0 ? -1 : joints_[static_cast<std::size_t>(joint)].parent_link;
    }
  return out;
}

int RobotModel::link_index(const std::string& name) const {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::joint_index(const std::string& name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

std::size_t RobotModel::sphere_count() const {
  std::size_t n = 0;
  for (const auto& s : spheres_) n += s.size();
  return n;
}

LinkPoses RobotModel::forward_kinematics(const std::map<std::string, double>& values,
                                         std::vector<std::string>* report) const {
  const auto note = [&](std::string text) {
    if (report) report->push_back(std::move(text));
  };
  for (const auto& [name, value] : values) {
    const int j = joint_index(name);
    if (j < 0) note("unknown joint '" + name + "' ignored");
    else if (joints_[static_cast<std::size_t>(j)].type == JointType::kFixed) note("joint '" + name + "' is fixed; its value is ignored");
  }
  LinkPoses poses(links_.size(), Eigen::Isometry3d::Identity());
  for (const RobotJoint& joint : joints_) {  // parents first
    double q = 0.0;
    if (joint.type != JointType::kFixed) {
      const auto it = values.find(joint.name);
      if (it == values.end()) {
        note("joint '" + joint.name + "' missing; using its default");
      } else if (!std::isfinite(it->second)) {
        note("joint '" + joint.name + "' is not finite; using its default");
      } else {
        q = it->second;
      }
      if (joint.limited && (q < joint.lower || q > joint.upper)) {
        if (it != values.end() && std::isfinite(it->second)) note("joint '" + joint.name + "' clamped to its limits");
        q = std::clamp(q, joint.lower, joint.upper);
      }
    }
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (joint.type == JointType::kRevolute || joint.type == JointType::kContinuous) {
      motion.rotate(Eigen::AngleAxisd(q, joint.axis));
    } else if (joint.type == JointType::kPrismatic) {
      motion.translate(q * joint.axis);
    }
    poses[static_cast<std::size_t>(joint.child_link)] = poses[static_cast<std::size_t>(joint.parent_link)] * joint.origin * motion;
  }
  return poses;
}

void RobotModel::spheres_in_root(const LinkPoses& poses, const std::vector<std::string>& names, SphereCloud& out) const {
  std::vector<int> chosen;
  if (names.empty()) {
    for (std::size_t i = 0; i < links_.size(); ++i) chosen.push_back(static_cast<int>(i));
  }
  for (const std::string& name : names) {
    const int i = link_index(name);
    if (i < 0) throw ModelError(source_ + ": no link '" + name + "'");
    chosen.push_back(i);
  }
  for (const int i : chosen) {
    const Eigen::Isometry3d& pose = poses.at(static_cast<std::size_t>(i));
    for (const LinkSphere& s : spheres_[static_cast<std::size_t>(i)]) {
      const Eigen::Vector3d c = pose * s.center_m;
      out.cx.push_back(c.x()), out.cy.push_back(c.y()), out.cz.push_back(c.z()), out.r.push_back(s.radius_m);
      out.link.push_back(i);
    }
  }
}

}  // namespace contactfuse
