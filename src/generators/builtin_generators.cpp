// The built-in generators as Generator classes (builtin_generators.hpp): each wraps its §4.4–4.5
// generator with the frame inputs it runs on and the state it keeps between frames.
#include "generators/builtin_generators.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <utility>

#include "core/morton_grid.hpp"
#include "grid/morton.hpp"

namespace contactfuse {
namespace {

/// The range generator's occluders: the table plane and the static boxes.
Scene build_scene(const GeneratorSetConfig& c) {
  Scene scene;
  if (c.table) scene.add_table_plane(c.table_height_m, c.table_half_size_m);
  for (std::size_t i = 0; i < c.scene_boxes.size(); ++i) {
    const NullBox& b = c.scene_boxes[i];
    Eigen::Isometry3d centre = Eigen::Isometry3d::Identity();
    centre.translation() = (b.min_m + b.max_m) / 2;
    scene.add_mesh("scene box " + std::to_string(i), TriangleMesh::box(b.max_m - b.min_m), centre);
  }
  scene.commit();
  return scene;
}

/// Adds to `swept` every voxel whose centre lies deeper than `margin_m` inside one of the spheres:
/// deeper than that inside the union too. New voxels take slots in ascending code order.
void sweep_spheres(const SphereCloud& s, double margin_m, MortonGrid& swept) {
  const double voxel_m = swept.voxel_size_m();
  std::vector<std::uint64_t> fresh;
  for (std::size_t j = 0; j < s.size(); ++j) {
    const double reach = s.r[j] - margin_m;
    if (reach <= 0) continue;
    const Eigen::Vector3d c(s.cx[j], s.cy[j], s.cz[j]);
    if (std::pow(2.0 * reach / voxel_m, 3) > 1e7)
      throw InputError("null generator: a sphere of radius " + std::to_string(s.r[j]) +
                       " m sweeps more than 1e7 voxels of " + std::to_string(voxel_m) + " m");
    kernels::VoxelIndex lo, hi;
    if (!kernels::voxel_index_of(c.x() - reach, voxel_m, lo.x) ||
        !kernels::voxel_index_of(c.y() - reach, voxel_m, lo.y) ||
        !kernels::voxel_index_of(c.z() - reach, voxel_m, lo.z) ||
        !kernels::voxel_index_of(c.x() + reach, voxel_m, hi.x) ||
        !kernels::voxel_index_of(c.y() + reach, voxel_m, hi.y) ||
        !kernels::voxel_index_of(c.z() + reach, voxel_m, hi.z))
      continue;  // off the grid: nothing there can be fused either
    for (std::int32_t x = lo.x; x <= hi.x; ++x)
      for (std::int32_t y = lo.y; y <= hi.y; ++y)
        for (std::int32_t z = lo.z; z <= hi.z; ++z) {
          const Eigen::Vector3d centre(kernels::voxel_centre(x, voxel_m), kernels::voxel_centre(y, voxel_m),
                                       kernels::voxel_centre(z, voxel_m));
          if ((centre - c).norm() < reach) fresh.push_back(kernels::encode_morton({x, y, z}));
        }
  }
  std::sort(fresh.begin(), fresh.end());
  fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
  std::erase_if(fresh, [&](std::uint64_t code) { return swept.find(code) != kernels::kNoSlot; });
  swept.reserve(swept.size() + fresh.size());
  for (const std::uint64_t code : fresh) swept.append(code);
}

/// §4.4.2: a pressed taxel's surface patch.
class TactileBuiltin final : public Generator {
 public:
  TactileBuiltin(const RobotModel& robot, const SensorModel& sensors, const TactileGeneratorConfig& config)
      : tactile_(robot, sensors, config) {}
  [[nodiscard]] unsigned inputs() const override { return kTactileInput; }
  HypothesisCloud generate(const SensorFrame& frame, const GeneratorContext& context) override {
    return tactile_.generate(frame.tactile, context.poses, frame.t_s);
  }

 private:
  TactileGenerator tactile_;
};

/// §4.4.3: the wrench's line of action on the sensor's links.
class ForceTorqueBuiltin final : public Generator {
 public:
  ForceTorqueBuiltin(const RobotModel& robot, const SensorModel& sensors, const ForceTorqueGeneratorConfig& config)
      : bias_(config.bias), steady_(config.steady) {
    if (sensors.force_torque_link >= 0) force_torque_.emplace(robot, sensors, config);
  }
  [[nodiscard]] unsigned inputs() const override { return kWrenchInput; }
  HypothesisCloud generate(const SensorFrame& frame, const GeneratorContext& context) override {
    if (!force_torque_) throw InputError("a wrench arrived but the sensor model has no force_torque sensor");
    // The hand's weight off first, then the offset learnt on contact-free readings (wrench_bias.hpp),
    // then a steady contact's readings averaged (steady_wrench.hpp).
    const Wrench contact = steady_.average(bias_.remove(force_torque_->contact_wrench(*frame.wrench, context.poses)));
    return force_torque_->line_of_action(contact, context.poses, frame.t_s);
  }

 private:
  std::optional<ForceTorqueGenerator> force_torque_;
  WrenchBias bias_;
  SteadyWrench steady_;
};

/// §4.4.4: the object's motion seen by the depth camera; its first cloud builds the OGM (step 1).
class RangeBuiltin final : public Generator {
 public:
  RangeBuiltin(const RobotModel& robot, const SensorModel& sensors, const GeneratorSetConfig& config)
      : sensors_(sensors), source_(config.range.config.source), scene_(build_scene(config)),
        range_(robot, scene_, config.range.config) {}
  [[nodiscard]] unsigned inputs() const override { return kPointsInput; }
  [[nodiscard]] bool reads_points_in_root(const SensorFrame& /*frame*/) const override { return true; }
  [[nodiscard]] bool has_first_view() const { return initialized_; }
  HypothesisCloud generate(const SensorFrame& frame, const GeneratorContext& context) override {
    if (!context.points_error.empty()) throw InputError(context.points_error);
    if (!sensors_.camera) throw InputError("object points arrived but the sensor model has no depth_camera");
    const DepthCamera& camera = *sensors_.camera;
    const Eigen::Isometry3d camera_pose = context.poses.at(static_cast<std::size_t>(camera.link)) * camera.pose;
    if (initialized_) return range_.generate(context.poses, *context.points_in_root, frame.t_s);
    range_.initialize(camera_pose.translation(), *context.points_in_root);
    initialized_ = range_.ogm_voxels() > 0;  // a view left empty (all on the table) waits for the next
    HypothesisCloud none;
    none.source = source_;
    none.t_s = frame.t_s;
    return none;
  }
  [[nodiscard]] std::vector<std::string> take_warnings() override { return range_.last_warnings(); }

 private:
  const SensorModel& sensors_;
  std::string source_;
  Scene scene_;  // before range_, which refers to it
  RangeGenerator range_;
  bool initialized_ = false;
};

/// §4.4.5: where the compliant joints' deflection says the fingers are pressed.
class FingerPoseBuiltin final : public Generator {
 public:
  FingerPoseBuiltin(const RobotModel& robot, const SensorModel& sensors, const FingerPoseConfig& config)
      : compliant_(!sensors.compliant_joints.empty()), finger_pose_(robot, sensors.compliant_joints, config) {}
  [[nodiscard]] unsigned inputs() const override { return kJointsInput; }
  [[nodiscard]] bool runs_on(const FrameInputs& frame) const override { return frame.joints_fresh && compliant_; }
  [[nodiscard]] bool reads_link_poses() const override { return false; }
  HypothesisCloud generate(const SensorFrame& frame, const GeneratorContext& /*context*/) override {
    return finger_pose_.generate(frame.joints, frame.hand_commanded || frame.hand_actuated, frame.t_s);
  }

 private:
  bool compliant_;
  FingerPoseGenerator finger_pose_;
};

/// §4.5.1: the hand's predicted surface; a frame with held joints delivers the last prediction again.
class MotionBuiltin final : public Generator {
 public:
  MotionBuiltin(const RobotModel& robot, const MotionEstimationConfig& config) : motion_(robot, config) {}
  [[nodiscard]] unsigned inputs() const override { return kJointsInput; }
  [[nodiscard]] bool runs_on(const FrameInputs& frame) const override {
    return (frame.present & kJointsInput) != 0 || (frame.joints_fresh && last_.has_value());
  }
  [[nodiscard]] bool reads_link_poses() const override { return false; }
  HypothesisCloud generate(const SensorFrame& frame, const GeneratorContext& /*context*/) override {
    if (!frame.joints_updated) {  // held: the prediction from the newest joint state stands
      HypothesisCloud again = *last_;
      again.t_s = frame.t_s;
      return again;
    }
    last_.reset();  // a failure below leaves nothing stale to repeat on the held frames
    HypothesisCloud cloud = motion_.generate(frame.joints, frame.t_s);
    last_ = cloud;
    return cloud;
  }

 private:
  MotionEstimationGenerator motion_;
  std::optional<HypothesisCloud> last_;
};

/// §4.5.2: the simulated hand against the perceived object, one simulator per mesh, built at its
/// first pose; the pose is refined on the object points first when simulator.refine is on.
class SimulatorBuiltin final : public Generator {
 public:
  SimulatorBuiltin(const RobotModel& robot, const GeneratorSetConfig& config)
      : robot_(robot), config_(config.simulator.config), mesh_(config.simulator_mesh) {
    // Checks now what only the robot can tell: the links, and the surface sampling of their spheres.
    SimulatorGenerator probe(robot, TriangleMesh::box({0.1, 0.1, 0.1}), config_);
  }
  [[nodiscard]] unsigned inputs() const override { return kObjectInput; }
  [[nodiscard]] bool reads_points_in_root(const SensorFrame& frame) const override {
    return config_.refine.enabled && frame.points.has_value();
  }
  HypothesisCloud generate(const SensorFrame& frame, const GeneratorContext& context) override {
    const bool refine = reads_points_in_root(frame);
    if (refine && !context.points_error.empty())
      warnings_.push_back("simulator generator: pose not refined on the object points: " + context.points_error);
    const std::string& mesh = mesh_.empty() ? frame.object->mesh_path : mesh_;
    if (mesh.empty())
      throw InputError("the object pose names no mesh: give the record a \"mesh\" or set generators.simulator.mesh");
    auto it = simulators_.find(mesh);
    if (it == simulators_.end())
      it = simulators_.emplace(mesh, std::make_unique<SimulatorGenerator>(robot_, TriangleMesh::load(mesh), config_))
               .first;
    return it->second->generate(context.poses, frame.object->pose, frame.t_s,
                                refine ? context.points_in_root : nullptr);
  }
  [[nodiscard]] std::vector<std::string> take_warnings() override { return std::exchange(warnings_, {}); }

 private:
  const RobotModel& robot_;
  SimulatorGeneratorConfig config_;
  std::string mesh_;  // GeneratorSetConfig::simulator_mesh
  std::map<std::string, std::unique_ptr<SimulatorGenerator>> simulators_;  // by mesh path
  std::vector<std::string> warnings_;
};

/// §4.2.1: null space, the configured boxes and (null_swept) the space the robot has swept so far.
class NullBuiltin final : public Generator {
 public:
  NullBuiltin(const RobotModel& robot, const GeneratorSetConfig& config)
      : robot_(robot), config_(config.null.config), boxes_(config.null_boxes), swept_on_(config.null_swept),
        margin_m_(config.null_swept_margin_m), links_(config.null_swept_links), swept_(config.null.config.spacing_m) {
    for (const std::string& l : links_)
      if (robot.link_index(l) < 0) throw ModelError("null generator: no link '" + l + "' to sweep");
  }
  [[nodiscard]] unsigned inputs() const override { return kEveryFrame; }
  [[nodiscard]] bool runs_on(const FrameInputs& /*frame*/) const override { return !boxes_.empty() || swept_on_; }
  // Only a frame with a joint state sweeps, and forward kinematics runs on every such frame.
  [[nodiscard]] bool reads_link_poses() const override { return false; }
  HypothesisCloud generate(const SensorFrame& frame, const GeneratorContext& context) override {
    HypothesisCloud cloud = null_box_cloud(boxes_, frame.t_s, config_);
    if (!swept_on_) return cloud;
    if (frame.joints_updated) {
      SphereCloud spheres;
      robot_.spheres_in_root(context.poses, links_, spheres);
      sweep_spheres(spheres, margin_m_, swept_);
    }
    cloud.reserve(cloud.size() + swept_.size());
    for (const std::uint64_t code : swept_.codes()) {
      const Eigen::Vector3d centre = swept_.centre(code);
      cloud.push_back(centre.x(), centre.y(), centre.z(), 1.0);
    }
    return cloud;
  }

 private:
  const RobotModel& robot_;
  NullBoxConfig config_;
  std::vector<NullBox> boxes_;
  bool swept_on_;
  double margin_m_;
  std::vector<std::string> links_;
  MortonGrid swept_;  // voxels swept by the robot so far, at the null spacing
};

}  // namespace

namespace {

/// A table entry for the slot `Slot` of GeneratorSetConfig.
template <auto Slot>
BuiltinKind kind(const char* name,
                 std::unique_ptr<Generator> (*make)(const RobotModel&, const SensorModel&, const GeneratorSetConfig&)) {
  return {name,
          [](const GeneratorSetConfig& c) {
            const auto& s = c.*Slot;
            return BuiltinKind::Slot{s.enabled, s.replace, &s.config.source};
          },
          [](GeneratorSetConfig& c) { return &(c.*Slot).enabled; }, make};
}

}  // namespace

const std::vector<BuiltinKind>& builtin_kinds() {
  using G = GeneratorSetConfig;
  using R = const RobotModel&;
  using S = const SensorModel&;
  static const std::vector<BuiltinKind> kinds = {
      kind<&G::tactile>("tactile",
                        [](R r, S s, const G& c) -> std::unique_ptr<Generator> {
                          return std::make_unique<TactileBuiltin>(r, s, c.tactile.config);
                        }),
      kind<&G::force_torque>("force_torque",
                             [](R r, S s, const G& c) -> std::unique_ptr<Generator> {
                               return std::make_unique<ForceTorqueBuiltin>(r, s, c.force_torque.config);
                             }),
      kind<&G::range>("range", [](R r, S s, const G& c) { return make_range_generator(r, s, c); }),
      kind<&G::finger_pose>("finger_pose",
                            [](R r, S s, const G& c) -> std::unique_ptr<Generator> {
                              return std::make_unique<FingerPoseBuiltin>(r, s, c.finger_pose.config);
                            }),
      kind<&G::motion>("motion",
                       [](R r, S, const G& c) -> std::unique_ptr<Generator> {
                         return std::make_unique<MotionBuiltin>(r, c.motion.config);
                       }),
      kind<&G::simulator>(
          "simulator",
          [](R r, S, const G& c) -> std::unique_ptr<Generator> { return std::make_unique<SimulatorBuiltin>(r, c); }),
      kind<&G::null>(
          "null", [](R r, S, const G& c) -> std::unique_ptr<Generator> { return std::make_unique<NullBuiltin>(r, c); }),
  };
  return kinds;
}

std::vector<BuiltinSource> builtin_sources(const GeneratorSetConfig& c) {
  std::vector<BuiltinSource> out;
  for (const BuiltinKind& k : builtin_kinds()) out.push_back({k.name, k.slot(c).source});
  return out;
}

std::vector<BuiltinGenerator> make_builtin_generators(const RobotModel& robot, const SensorModel& sensors,
                                                      const GeneratorSetConfig& c) {
  std::vector<BuiltinGenerator> set;
  for (const BuiltinKind& k : builtin_kinds()) {
    const BuiltinKind::Slot slot = k.slot(c);
    set.push_back({k.name, slot.enabled, slot.replace, k.make(robot, sensors, c)});
  }
  return set;
}

std::unique_ptr<Generator> make_range_generator(const RobotModel& robot, const SensorModel& sensors,
                                                const GeneratorSetConfig& config) {
  return std::make_unique<RangeBuiltin>(robot, sensors, config);
}

bool range_has_first_view(const Generator& range) {
  const auto* r = dynamic_cast<const RangeBuiltin*>(&range);
  return r != nullptr && r->has_first_view();
}

}  // namespace contactfuse
