#include "contactfuse/generator_set.hpp"

#include <cmath>
#include <functional>
#include <map>

#include <tbb/task_arena.h>
#include <tbb/task_group.h>

namespace contactfuse {
namespace {

/// The generator order of the header: the order clouds come back in.
enum Slot { kTactile, kForceTorque, kRange, kFingerPose, kMotion, kSimulator, kNull, kSlots };
constexpr const char* kNames[kSlots] = {"tactile", "force_torque", "range", "finger_pose", "motion", "simulator", "null"};

void check_null_boxes(const GeneratorSetConfig& c) {
  if (!(std::isfinite(c.null.config.spacing_m) && c.null.config.spacing_m > 0))
    throw InputError("null generator: spacing_m must be > 0");
  for (std::size_t i = 0; i < c.null_boxes.size(); ++i) {
    const NullBox& b = c.null_boxes[i];
    if (!b.min_m.allFinite() || !b.max_m.allFinite() || (b.max_m.array() < b.min_m.array()).any())
      throw InputError("null generator: box " + std::to_string(i) + " needs finite min <= max on every axis");
  }
}

}  // namespace

struct GeneratorSet::Impl {
  const RobotModel& robot;
  const SensorModel& sensors;
  GeneratorSetConfig config;
  tbb::task_arena arena;
  Scene table;
  std::optional<TactileGenerator> tactile;
  std::optional<ForceTorqueGenerator> force_torque;
  std::optional<RangeGenerator> range;
  bool range_initialized = false;
  std::optional<FingerPoseGenerator> finger_pose;
  std::optional<MotionEstimationGenerator> motion;
  std::map<std::string, std::unique_ptr<SimulatorGenerator>> simulators;  // by mesh path
  ReportOnce reports;

  Impl(const RobotModel& r, const SensorModel& s, GeneratorSetConfig c)
      : robot(r), sensors(s), config(std::move(c)), arena(config.threads > 0 ? config.threads : tbb::task_arena::automatic) {}
};

GeneratorSet::GeneratorSet(const RobotModel& robot, const SensorModel& sensors, GeneratorSetConfig config) {
  if (config.threads < 0) throw InputError("threads must be >= 0 (0 = all cores)");
  impl_ = std::make_unique<Impl>(robot, sensors, std::move(config));
  Impl& m = *impl_;
  const GeneratorSetConfig& c = m.config;
  // Every generator is built (and so checks its parameters) now, not at the first frame that needs it.
  m.tactile.emplace(robot, sensors, c.tactile.config);
  if (sensors.force_torque_link >= 0) m.force_torque.emplace(robot, sensors, c.force_torque.config);
  if (c.table) {
    if (!(std::isfinite(c.table_height_m) && std::isfinite(c.table_half_size_m) && c.table_half_size_m > 0))
      throw InputError("scene: the table needs a finite height and a half size > 0");
    m.table.add_table_plane(c.table_height_m, c.table_half_size_m);
  }
  m.table.commit();
  m.range.emplace(robot, m.table, c.range.config);
  m.finger_pose.emplace(robot, sensors.compliant_joints, c.finger_pose.config);
  m.motion.emplace(robot, c.motion.config);
  SimulatorGenerator probe(robot, TriangleMesh::box({0.1, 0.1, 0.1}), c.simulator.config);  // checks the parameters
  check_null_boxes(c);
}

GeneratorSet::~GeneratorSet() = default;
GeneratorSet::GeneratorSet(GeneratorSet&&) noexcept = default;
GeneratorSet& GeneratorSet::operator=(GeneratorSet&&) noexcept = default;
const GeneratorSetConfig& GeneratorSet::config() const { return impl_->config; }

GeneratedClouds GeneratorSet::generate(const SensorFrame& frame) {
  Impl& m = *impl_;
  const GeneratorSetConfig& c = m.config;
  const double t = frame.t_s;
  GeneratedClouds out;

  const bool run[kSlots] = {
      c.tactile.enabled && !frame.tactile.empty(),
      c.force_torque.enabled && frame.wrench.has_value(),
      c.range.enabled && frame.points.has_value(),
      c.finger_pose.enabled && frame.joints_updated && !m.sensors.compliant_joints.empty(),
      c.motion.enabled && frame.joints_updated,
      c.simulator.enabled && frame.object.has_value(),
      c.null.enabled && !c.null_boxes.empty(),
  };
  // Forward kinematics once for every generator that needs link poses.
  LinkPoses poses;
  if (run[kTactile] || run[kForceTorque] || run[kRange] || run[kSimulator]) {
    std::vector<std::string> report;
    poses = m.robot.forward_kinematics(frame.joints, &report);
    out.warnings = m.reports.filter(report);
  }

  std::optional<HypothesisCloud> clouds[kSlots];
  std::string errors[kSlots];
  std::function<HypothesisCloud()> jobs[kSlots];
  jobs[kTactile] = [&] { return m.tactile->generate(frame.tactile, poses, t); };
  jobs[kForceTorque] = [&] {
    if (!m.force_torque) throw InputError("a wrench arrived but the sensor model has no force_torque sensor");
    return m.force_torque->generate(frame.wrench->force_n, frame.wrench->torque_nm, poses, t);
  };
  jobs[kRange] = [&] {
    if (!m.sensors.camera) throw InputError("object points arrived but the sensor model has no depth_camera");
    const DepthCamera& camera = *m.sensors.camera;
    const Eigen::Isometry3d camera_pose = poses.at(static_cast<std::size_t>(camera.link)) * camera.pose;
    PointCloudSoA root = *frame.points;
    if (frame.points_in_camera_frame)
      for (std::size_t i = 0; i < root.size(); ++i) {
        const Eigen::Vector3d p = camera_pose * Eigen::Vector3d(root.x[i], root.y[i], root.z[i]);
        root.x[i] = p.x(), root.y[i] = p.y(), root.z[i] = p.z();
      }
    if (m.range_initialized) return m.range->generate(poses, root, t);
    m.range->initialize(camera_pose.translation(), root);  // step 1: the first cloud builds the OGM
    m.range_initialized = true;
    HypothesisCloud none;
    none.source = c.range.config.source;
    none.t_s = t;
    return none;
  };
  jobs[kFingerPose] = [&] { return m.finger_pose->generate(frame.joints, frame.hand_commanded || frame.hand_actuated, t); };
  jobs[kMotion] = [&] { return m.motion->generate(frame.joints, t); };
  jobs[kSimulator] = [&] {
    const std::string& mesh = c.simulator_mesh.empty() ? frame.object->mesh_path : c.simulator_mesh;
    if (mesh.empty())
      throw InputError("the object pose names no mesh: give the record a \"mesh\" or set generators.simulator.mesh");
    auto it = m.simulators.find(mesh);
    if (it == m.simulators.end())
      it = m.simulators.emplace(mesh, std::make_unique<SimulatorGenerator>(m.robot, TriangleMesh::load_obj(mesh), c.simulator.config)).first;
    return it->second->generate(poses, frame.object->pose, t);
  };
  jobs[kNull] = [&] { return null_box_cloud(c.null_boxes, t, c.null.config); };

  // Each job touches only its own generator and slot, so they may run at once (seed §4.6.1: the
  // generators are independent processes); the slots keep the order fixed.
  m.arena.execute([&] {
    tbb::task_group group;
    for (int s = 0; s < kSlots; ++s)
      if (run[s])
        group.run([&, s] {
          try {
            clouds[s] = jobs[s]();
          } catch (const std::exception& e) {  // InputError, ModelError, SceneError, bad_alloc: this generator only
            errors[s] = e.what();
          }
        });
    group.wait();
  });
  for (int s = 0; s < kSlots; ++s) {
    if (clouds[s]) out.clouds.push_back(std::move(*clouds[s]));
    if (!errors[s].empty()) out.failures.push_back({kNames[s], errors[s]});
  }
  return out;
}

}  // namespace contactfuse
