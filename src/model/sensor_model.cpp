#include "contactfuse/model/sensor_model.hpp"

#include <cmath>
#include <filesystem>

#include <yaml-cpp/yaml.h>

#include "util/yaml_reader.hpp"

namespace contactfuse {
namespace {

using Reader = YamlReader<ModelError>;

/// The link a sensor is mounted on: parent["link"], which must name a link of the robot.
int link_of(const Reader& r, const YAML::Node& parent, const RobotModel& robot, const std::string& what) {
  const std::string name = r.get<std::string>(parent, "link", what);
  const int index = robot.link_index(name);
  if (index < 0) r.fail(parent["link"], what + ": link '" + name + "' is not in the robot");
  return index;
}

/// parent[key] as [a, b, c], or zero when the key is absent.
Eigen::Vector3d vec3_or_zero(const Reader& r, const YAML::Node& parent, const char* key, const std::string& what) {
  const YAML::Node n = parent[key];
  return n ? r.vec3(n, what + ": '" + key + "'") : Eigen::Vector3d::Zero();
}

}  // namespace

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d TactilePad::taxel_in_link(int i, int j) const {
  const Eigen::Vector3d in_pad((i - (rows - 1) / 2.0) * pitch_m, (j - (cols - 1) / 2.0) * pitch_m, 0.0);
  return origin * in_pad;
}

SensorModel read_sensors(const YAML::Node& root, const Reader& r, const RobotModel& robot);

SensorModel SensorModel::from_yaml_file(const std::string& path, const RobotModel& robot) {
  const Reader r(path, "sensor file");
  if (!r.root().IsMap()) throw ModelError(path + ": expected a map of sensors");
  return r.guarded([&] { return read_sensors(r.root(), r, robot); });
}

SensorModel read_sensors(const YAML::Node& root, const Reader& r, const RobotModel& robot) {
  SensorModel out;
  r.known_keys(root, "the sensor file", {"force_torque", "tactile_pads", "depth_camera", "compliant_joints"});
  if (const YAML::Node ft = root["force_torque"]) {
    r.known_keys(ft, "force_torque", {"link", "hand_mass_kg", "hand_com"});
    out.force_torque_link = link_of(r, ft, robot, "force_torque");
    if (const YAML::Node m = ft["hand_mass_kg"]) {
      const double mass = r.get<double>(ft, "hand_mass_kg", "force_torque");
      if (!(std::isfinite(mass) && mass >= 0 && mass <= 1000))
        r.fail(m, "force_torque: hand_mass_kg must lie in [0, 1000] kg");
      out.hand_mass_kg = mass;
      out.hand_com_m = vec3_or_zero(r, ft, "hand_com", "force_torque");
      if (!out.hand_com_m.allFinite() || out.hand_com_m.norm() > 10)
        r.fail(m, "force_torque: hand_com must be finite, within 10 m");
    } else if (ft["hand_com"]) {
      r.fail(ft["hand_com"], "force_torque: hand_com needs hand_mass_kg");
    }
  }
  if (const YAML::Node pads = root["tactile_pads"]) {
    if (!pads.IsSequence()) r.fail(pads, "tactile_pads must be a list");
    for (const YAML::Node& p : pads) {
      TactilePad pad;
      r.known_keys(p, "a tactile pad", {"id", "link", "xyz", "rpy", "rows", "cols", "pitch"});
      pad.id = r.get<std::string>(p, "id", "tactile pad");
      const std::string what = "tactile pad '" + pad.id + "'";
      pad.link = link_of(r, p, robot, what);
      const Eigen::Vector3d xyz = vec3_or_zero(r, p, "xyz", what), rpy = vec3_or_zero(r, p, "rpy", what);
      pad.origin.linear() = rotation_from_rpy(rpy.x(), rpy.y(), rpy.z());
      pad.origin.translation() = xyz;
      pad.rows = r.get<int>(p, "rows", what);
      pad.cols = r.get<int>(p, "cols", what);
      pad.pitch_m = r.get<double>(p, "pitch", what);
      if (pad.rows <= 0 || pad.cols <= 0 || !(pad.pitch_m > 0.0) || !std::isfinite(pad.pitch_m))
        r.fail(p, what + ": rows and cols must be > 0 and pitch a positive length");
      if (!pad.within_limits())
        r.fail(p, what + ": " + std::to_string(pad.rows) + " x " + std::to_string(pad.cols) +
                      " taxels is too many; rows and cols must be at most " + std::to_string(TactilePad::kMaxSide) +
                      " and rows x cols at most " + std::to_string(TactilePad::kMaxTaxels));
      for (const TactilePad& other : out.pads)
        if (other.id == pad.id) r.fail(p, what + " is listed twice");
      out.pads.push_back(pad);
    }
  }
  if (const YAML::Node cam = root["depth_camera"]) {
    DepthCamera c;
    r.known_keys(cam, "depth_camera", {"link", "xyz", "rpy", "width", "height", "fx", "fy", "cx", "cy"});
    c.link = link_of(r, cam, robot, "depth_camera");
    const Eigen::Vector3d xyz = vec3_or_zero(r, cam, "xyz", "depth_camera"),
                          rpy = vec3_or_zero(r, cam, "rpy", "depth_camera");
    c.pose.linear() = rotation_from_rpy(rpy.x(), rpy.y(), rpy.z());
    c.pose.translation() = xyz;
    c.width = r.get<int>(cam, "width", "depth_camera"), c.height = r.get<int>(cam, "height", "depth_camera");
    c.fx = r.get<double>(cam, "fx", "depth_camera"), c.fy = r.get<double>(cam, "fy", "depth_camera");
    c.cx = r.get<double>(cam, "cx", "depth_camera"), c.cy = r.get<double>(cam, "cy", "depth_camera");
    if (c.width <= 0 || c.height <= 0 || !(c.fx > 0) || !(c.fy > 0))
      r.fail(cam, "depth_camera: width, height, fx and fy must be > 0");
    if (!std::isfinite(c.fx) || !std::isfinite(c.fy) || !std::isfinite(c.cx) || !std::isfinite(c.cy))
      r.fail(cam, "depth_camera: fx, fy, cx and cy must be finite");
    if (!c.within_limits())
      r.fail(cam, "depth_camera: " + std::to_string(c.width) + " x " + std::to_string(c.height) +
                      " pixels is too many; width and height must be at most " + std::to_string(DepthCamera::kMaxSide) +
                      " and width x height at most " + std::to_string(DepthCamera::kMaxPixels));
    out.camera = c;
  }
  if (const YAML::Node joints = root["compliant_joints"]) {
    if (!joints.IsSequence()) r.fail(joints, "compliant_joints must be a list of joint names");
    for (const YAML::Node& j : joints) {
      const std::string name = j.as<std::string>();
      const int index = robot.joint_index(name);
      if (index < 0) r.fail(j, "compliant joint '" + name + "' is not in the robot");
      if (robot.joints()[static_cast<std::size_t>(index)].type == JointType::kFixed)
        r.fail(j, "compliant joint '" + name + "' is fixed");
      if (robot.joints()[static_cast<std::size_t>(index)].mimic_of >= 0)
        r.fail(j, "compliant joint '" + name + "' follows another joint (<mimic>): its value is not its own");
      out.compliant_joints.push_back(index);
    }
  }
  return out;
}

RobotDescription load_robot_description(const std::string& dir, const SphereLoadOptions& options) {
  const std::filesystem::path base(dir);
  RobotModel robot = RobotModel::from_urdf_file((base / "robot.urdf").string());
  const std::filesystem::path spheres = base / "spheres.yml", sensors = base / "sensors.yml";
  std::error_code error;
  if (!std::filesystem::exists(spheres, error))
    throw ModelError("no sphere model '" + spheres.string() + "': the generators need one");
  SphereLoadReport report = robot.load_sphere_yaml(spheres.string(), options);
  SensorModel model;
  if (std::filesystem::exists(sensors, error)) model = SensorModel::from_yaml_file(sensors.string(), robot);
  return {std::move(robot), std::move(model), std::move(report)};
}

}  // namespace contactfuse
