#include "contactfuse/streams/pipeline.hpp"

#include <cmath>
#include <exception>
#include <limits>
#include <utility>

#include "contactfuse/core/errors.hpp"
#include "io/sensor_checks.hpp"
#include "streams/frame_fusion.hpp"
#include "util/text_format.hpp"

namespace contactfuse {

struct Pipeline::Impl {
  Impl(RobotDescription description, RunConfig run_config)
      : robot(std::move(description)), config((run_config.validate(), std::move(run_config))),
        generators(robot.robot, robot.sensors, config.generators), integrator(config.integrator),
        // As `run`: a source is detached once its entries have expired.
        fusion(generators, integrator, config.integrator.timeout_s) {}

  RobotDescription robot;  // the generators hold references into it: Impl never moves
  RunConfig config;
  GeneratorSet generators;
  Integrator integrator;
  FrameFusion fusion;
  // The robot's state between steps, as a sensor log's reader keeps it.
  JointValues joints;
  double joints_t_s = -std::numeric_limits<double>::infinity();
  bool hand_commanded = false, hand_actuated = false;
  double newest_t_s = -std::numeric_limits<double>::infinity();
};

namespace {

void check_finite(const Eigen::Vector3d& v, const std::string& what) {
  if (!v.allFinite()) throw InputError(what + " must be finite");
}

/// The checks a sensor log's parser makes (io/sensor_checks.hpp, in its words), on readings given as
/// values; and what values can get wrong that a record cannot (a pad given twice, x, y, z of unequal
/// lengths, a pose that is not a rigid motion).
void check_readings(const SensorReadings& r, const SensorModel& sensors, double newest_t_s) {
  if (!std::isfinite(r.t_s)) throw InputError("t must be finite");
  if (!(r.t_s > newest_t_s))
    throw InputError("t = " + format_number(r.t_s) + " s is not after the previous step's " +
                     format_number(newest_t_s) + " s: one step a sensor frame, in time order");
  for (const auto& [joint, value] : r.joints) sensor_checks::check_joint("joints", joint, value);
  if (r.wrench)
    for (std::size_t i = 0; i < 6; ++i)
      sensor_checks::check_wrench_component(i, i < 3 ? r.wrench->force_n[static_cast<Eigen::Index>(i)]
                                                     : r.wrench->torque_nm[static_cast<Eigen::Index>(i - 3)]);
  for (std::size_t k = 0; k < r.tactile.size(); ++k) {
    const TactileReading& t = r.tactile[k];
    const TactilePad& pad = sensor_checks::tactile_pad(sensors, t.pad);
    for (std::size_t j = 0; j < k; ++j)
      if (r.tactile[j].pad == t.pad)
        throw InputError("pad " + json_quoted(t.pad) + " is given twice: one reading a pad");
    const std::size_t n = sensor_checks::taxel_count(pad);
    if (t.values.size() != n)
      throw InputError("pad " + json_quoted(t.pad) + " has " + std::to_string(pad.rows) + " x " +
                       std::to_string(pad.cols) + " = " + std::to_string(n) + " taxels, got " +
                       std::to_string(t.values.size()) + " values");
    try {
      for (std::size_t i = 0; i < n; ++i) sensor_checks::check_taxel(i, t.values[i]);
    } catch (const InputError& e) {
      throw InputError("pad " + json_quoted(t.pad) + ": " + e.what());
    }
  }
  if (r.points) {
    const PointCloudSoA& p = *r.points;
    if (p.y.size() != p.x.size() || p.z.size() != p.x.size())
      throw InputError("points has " + std::to_string(p.x.size()) + " x, " + std::to_string(p.y.size()) + " y and " +
                       std::to_string(p.z.size()) + " z values: one each a point");
    for (std::size_t i = 0; i < p.x.size(); ++i)
      if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]) || !std::isfinite(p.z[i]))
        throw InputError("point " + std::to_string(i) + " is not finite (drop a depth image's holes first)");
  }
  if (r.object) {
    check_finite(r.object->pose.translation(), "the object's position");
    const Eigen::Matrix3d rotation = r.object->pose.linear();
    if (!rotation.allFinite() || !((rotation * rotation.transpose() - Eigen::Matrix3d::Identity()).norm() <= 1e-6) ||
        !(rotation.determinant() > 0))
      throw InputError("the object's pose is not a rigid motion (its rotation must be orthonormal, determinant +1)");
  }
}

}  // namespace

ObjectPose object_pose(const Eigen::Vector3d& position_m, const Eigen::Vector4d& orientation_xyzw,
                       std::string mesh_path) {
  const Eigen::Quaterniond rotation(orientation_xyzw[3], orientation_xyzw[0], orientation_xyzw[1], orientation_xyzw[2]);
  ObjectPose pose;
  pose.mesh_path = std::move(mesh_path);
  pose.pose.linear() = sensor_checks::rotation_of(rotation);  // as a sensor log's object_pose record
  pose.pose.translation() = position_m;
  return pose;
}

Pipeline::Pipeline(RobotDescription robot, RunConfig config)
    : impl_(std::make_unique<Impl>(std::move(robot), std::move(config))) {}

Pipeline Pipeline::from_folder(const std::string& robot_dir, RunConfig config) {
  return Pipeline(load_robot_description(robot_dir), std::move(config));
}

Pipeline::~Pipeline() = default;
Pipeline::Pipeline(Pipeline&&) noexcept = default;
Pipeline& Pipeline::operator=(Pipeline&&) noexcept = default;

PipelineStep Pipeline::step(SensorReadings r) {
  Impl& m = *impl_;
  check_readings(r, m.robot.sensors, m.newest_t_s);
  SensorFrame frame;
  frame.t_s = r.t_s;
  if (!r.joints.empty()) {
    for (const auto& [joint, value] : r.joints) m.joints[joint] = value;
    m.joints_t_s = r.t_s;
    frame.joints_updated = true;
  }
  if (r.hand_commanded) m.hand_commanded = *r.hand_commanded;
  if (r.hand_actuated) m.hand_actuated = *r.hand_actuated;
  frame.joints = m.joints;
  frame.joints_t_s = m.joints_t_s;
  frame.hand_commanded = m.hand_commanded, frame.hand_actuated = m.hand_actuated;
  frame.wrench = r.wrench;
  frame.tactile = std::move(r.tactile);
  frame.points = std::move(r.points);
  frame.points_in_camera_frame = r.points_in_camera_frame;
  frame.object = std::move(r.object);
  m.newest_t_s = r.t_s;
  return step_frame(frame);
}

PipelineStep Pipeline::step_frame(const SensorFrame& frame) {
  Impl& m = *impl_;
  if (!std::isfinite(frame.t_s)) throw InputError("t must be finite");
  m.newest_t_s = std::max(m.newest_t_s, frame.t_s);
  GeneratedClouds generated = m.fusion.prepare(frame);
  PipelineStep out;
  out.clouds = generated.clouds.size();
  out.warnings = std::move(generated.warnings);
  out.failures = std::move(generated.failures);
  for (const HypothesisCloud& cloud : generated.clouds) {
    try {
      if (auto fused = m.fusion.fuse(cloud)) out.frames.push_back(std::move(*fused));
    } catch (const std::exception& e) {  // InputError (a point off the grid), FrameError, bad_alloc
      out.fusion_failures.push_back({cloud.source, cloud.t_s, e.what()});
    }
  }
  return out;
}

void Pipeline::set_scene(const SceneUpdate& scene) { impl_->generators.set_scene(scene); }

void Pipeline::add_generator(const std::string& name, std::unique_ptr<Generator> generator, bool replace) {
  impl_->generators.add_generator(name, std::move(generator), replace);
}

const RobotDescription& Pipeline::robot() const { return impl_->robot; }
const RunConfig& Pipeline::config() const { return impl_->config; }
const Integrator& Pipeline::integrator() const { return impl_->integrator; }

}  // namespace contactfuse
