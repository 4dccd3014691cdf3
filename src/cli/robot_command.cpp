// `contactfuse robot DIR`: loads a robot description and prints what it found.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/cli.hpp"
#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/sensor_model.hpp"

namespace contactfuse::cli {
namespace {

constexpr const char* kFooter =
    R"(By default it reads DIR/robot.urdf, DIR/spheres.yml and DIR/sensors.yml; the sphere and sensor
files are optional. data/robot/ is a complete example (data/make_robot.py).
  robot.urdf     kinematic tree: fixed, revolute, continuous and prismatic joints
  spheres.yml    collision_spheres: {link: [{center: [x, y, z], radius: r}, ...]}, link frames, metres;
                 or a cuRobo robot config (robot_cfg: kinematics: collision_spheres: map or FILE,
                 collision_link_names); a negative radius disables a sphere
  sensors.yml    force_torque: {link}, tactile_pads: [{id, link, xyz, rpy, rows, cols, pitch}],
                 depth_camera: {link, xyz, rpy, width, height, fx, fy, cx, cy}, compliant_joints: [names]
                 (unknown keys are errors, with FILE:LINE)
Formats: docs/robot.md.
Exit status: 0 loaded, 2 usage error or a file that cannot be used (the message names it).)";

struct RobotArgs {
  std::optional<std::string> dir, urdf, spheres, sensors;
  std::string output = "-";
  bool strict = false;
};

/// " at xyz (x, y, z) m, rpy (r, p, y) rad": a pose in its link, the URDF's convention.
std::string pose_text(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d t = pose.translation();
  // R = Rz(yaw) Ry(pitch) Rx(roll), pitch in [-pi/2, pi/2]: the angles a URDF author writes.
  const Eigen::Matrix3d& R = pose.linear();
  double roll = std::atan2(R(2, 1), R(2, 2)) + 0.0, pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0)) + 0.0,
         yaw = std::atan2(R(1, 0), R(0, 0)) + 0.0;  // + 0.0: no "-0" printed
  if (std::abs(R(2, 0)) > 1.0 - 1e-12) {  // pitch ±pi/2: only roll ∓ yaw is defined; say it as yaw, roll 0
    roll = 0.0;
    yaw = std::atan2(-R(0, 1), R(1, 1)) + 0.0;
  }
  std::ostringstream out;
  out << " at xyz (" << t.x() + 0.0 << ", " << t.y() + 0.0 << ", " << t.z() + 0.0 << ") m, rpy (" << roll << ", "
      << pitch << ", " << yaw << ") rad";
  return out.str();
}

int robot(const RobotArgs& args) {
  if (!args.dir && !args.urdf) return usage_error("robot", "missing DIR (a folder with robot.urdf), or --urdf FILE");
  namespace fs = std::filesystem;
  const fs::path base = args.dir.value_or(".");
  const auto optional_file = [&](const std::optional<std::string>& given,
                                 const char* name) -> std::optional<std::string> {
    if (given) return given;
    if (fs::exists(base / name)) return (base / name).string();
    return std::nullopt;
  };
  const std::string urdf_path = args.urdf.value_or((base / "robot.urdf").string());
  std::optional<RobotModel> model;
  std::optional<std::string> spheres_path, sensors_path;
  std::optional<SensorModel> sensor_model;
  SphereLoadReport sphere_report;
  try {
    model = RobotModel::from_urdf_file(urdf_path);
    spheres_path = optional_file(args.spheres, "spheres.yml");
    if (spheres_path) sphere_report = model->load_sphere_yaml(*spheres_path, {.strict_links = args.strict});
    sensors_path = optional_file(args.sensors, "sensors.yml");
    if (sensors_path) sensor_model = SensorModel::from_yaml_file(*sensors_path, *model);
  } catch (const ModelError& e) {
    std::cerr << "contactfuse robot: " << e.what() << '\n';
    return 2;
  }
  const RobotModel& robot = *model;
  OutputFile out_file;
  std::vector<ReadFile> reads = {{"URDF", urdf_path}};
  if (spheres_path) reads.push_back({"sphere model", *spheres_path});
  if (sensors_path) reads.push_back({"sensor description", *sensors_path});
  if (const auto error = open_output(args.output, reads, out_file)) return usage_error("robot", *error);
  std::ostream& out = out_file.is_open() ? static_cast<std::ostream&>(out_file.stream()) : std::cout;

  std::size_t counts[4] = {0, 0, 0, 0}, with_spheres = 0;
  for (const RobotJoint& j : robot.joints()) ++counts[static_cast<int>(j.type)];
  for (std::size_t l = 0; l < robot.links().size(); ++l) with_spheres += !robot.spheres(static_cast<int>(l)).empty();
  out << "robot " << robot.name() << " (" << urdf_path << ")\n"
      << "  " << robot.links().size() << " links, " << robot.joints().size() << " joints (" << counts[1]
      << " revolute, " << counts[2] << " continuous, " << counts[3] << " prismatic, " << counts[0] << " fixed), root "
      << robot.links().front().name << "\n"
      << "  " << robot.sphere_count() << " spheres on " << with_spheres << " links"
      << (spheres_path ? " (" + *spheres_path + ")" : std::string(" (no sphere model)")) << "\n";
  out << "joints:\n";
  for (const RobotJoint& j : robot.joints()) {
    out << "  " << std::left << std::setw(24) << j.name << std::setw(11) << to_string(j.type)
        << robot.links()[static_cast<std::size_t>(j.parent_link)].name << " -> "
        << robot.links()[static_cast<std::size_t>(j.child_link)].name;
    if (j.limited) out << "  [" << j.lower << ", " << j.upper << (j.type == JointType::kPrismatic ? "] m" : "] rad");
    out << '\n';
  }
  if (spheres_path) {
    out << "spheres per link:";
    for (std::size_t l = 0; l < robot.links().size(); ++l)
      if (const auto n = robot.spheres(static_cast<int>(l)).size(); n > 0)
        out << ' ' << robot.links()[l].name << '=' << n;
    out << '\n';
    if (sphere_report.disabled_spheres > 0)
      out << "  " << sphere_report.disabled_spheres << " disabled spheres (negative radius) skipped\n";
    if (sphere_report.links_left_out > 0)
      out << "  " << sphere_report.links_left_out << " links with spheres not in collision_link_names left out\n";
    for (const std::string& w : sphere_report.warnings) out << "  warning: " << w << '\n';
  }
  if (sensor_model) {
    const auto link = [&](int i) { return robot.links()[static_cast<std::size_t>(i)].name; };
    out << "sensors (" << *sensors_path << "):\n";
    out << "  force-torque: "
        << (sensor_model->force_torque_link >= 0 ? link(sensor_model->force_torque_link) + " (the wrench in its frame)"
                                                 : "none")
        << '\n';
    for (const TactilePad& p : sensor_model->pads)
      out << "  tactile pad " << p.id << " on " << link(p.link) << pose_text(p.origin) << ": " << p.rows << " x "
          << p.cols << " taxels, pitch " << p.pitch_m * 1000 << " mm\n";
    if (const auto& c = sensor_model->camera)
      out << "  depth camera on " << link(c->link) << pose_text(c->pose) << ": " << c->width << " x " << c->height
          << " px, fx " << c->fx << ", fy " << c->fy << ", cx " << c->cx << ", cy " << c->cy << '\n';
    out << "  compliant joints:";
    for (const int j : sensor_model->compliant_joints) out << ' ' << robot.joints()[static_cast<std::size_t>(j)].name;
    out << '\n';
  }
  out.flush();
  if (!out) {
    std::cerr << "contactfuse robot: write error on '" << (out_file.is_open() ? args.output : "<stdout>") << "'\n";
    return 2;
  }
  return commit_output("robot", out_file);
}

}  // namespace

Command add_robot_command(CLI::App& app) {
  auto args = std::make_shared<RobotArgs>();
  CLI::App* verb = app.add_subcommand("robot",
                                      "load a robot description (URDF, sphere model, sensors) and print\n"
                                      "a summary: links, joints with their limits, spheres per link, sensors");
  verb->footer(kFooter);
  verb->add_option("DIR", args->dir,
                   "folder of robot.urdf, spheres.yml and sensors.yml\n(needed unless --urdf is given)")
      ->type_name("");
  verb->add_option("--urdf", args->urdf, "the URDF to read instead of DIR/robot.urdf")->type_name("FILE");
  verb->add_option("--spheres", args->spheres, "the sphere model to read instead of DIR/spheres.yml")
      ->type_name("FILE");
  verb->add_option("--sensors", args->sensors, "the sensor description to read instead of DIR/sensors.yml")
      ->type_name("FILE");
  verb->add_flag("--strict", args->strict,
                 "a link of the sphere model that the URDF lacks is an error\n(by default its spheres are left out, "
                 "with a warning)");
  add_output_option(*verb, args->output, "where the summary goes");
  return [args] { return robot(*args); };
}

}  // namespace contactfuse::cli
