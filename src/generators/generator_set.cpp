#include "contactfuse/generators/generator_set.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <functional>
#include <map>
#include <optional>

#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include "contactfuse/core/voxel_grid.hpp"
#include "grid/morton.hpp"
#include "core/morton_grid.hpp"
#include "util/enum_table.hpp"
#include "util/report_once.hpp"

namespace contactfuse {
namespace {

/// The generator order of the header: the order clouds come back in.
enum Slot { kTactile, kForceTorque, kRange, kFingerPose, kMotion, kSimulator, kNull, kSlots };
constexpr EnumName<Slot> kNames[] = {
    {kTactile, "tactile"}, {kForceTorque, "force_torque"}, {kRange, "range"}, {kFingerPose, "finger_pose"},
    {kMotion, "motion"},   {kSimulator, "simulator"},      {kNull, "null"}};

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
    VoxelIndex lo, hi;
    if (!voxel_index_of(c.x() - reach, voxel_m, lo.x) || !voxel_index_of(c.y() - reach, voxel_m, lo.y) ||
        !voxel_index_of(c.z() - reach, voxel_m, lo.z) || !voxel_index_of(c.x() + reach, voxel_m, hi.x) ||
        !voxel_index_of(c.y() + reach, voxel_m, hi.y) || !voxel_index_of(c.z() + reach, voxel_m, hi.z))
      continue;  // off the grid: nothing there can be fused either
    for (std::int32_t x = lo.x; x <= hi.x; ++x)
      for (std::int32_t y = lo.y; y <= hi.y; ++y)
        for (std::int32_t z = lo.z; z <= hi.z; ++z) {
          const Eigen::Vector3d centre(voxel_centre(x, voxel_m), voxel_centre(y, voxel_m), voxel_centre(z, voxel_m));
          if ((centre - c).norm() < reach) fresh.push_back(kernels::encode_morton({x, y, z}));
        }
  }
  std::sort(fresh.begin(), fresh.end());
  fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
  std::erase_if(fresh, [&](std::uint64_t code) { return swept.find(code) != kernels::kNoSlot; });
  swept.reserve(swept.size() + fresh.size());
  for (const std::uint64_t code : fresh) swept.append(code);
}

/// The scene's own checks (GeneratorSetConfig::validate and set_scene).
void validate_scene(const GeneratorSetConfig& c) {
  if (c.table) {
    if (!std::isfinite(c.table_height_m)) throw InputError("scene: table_height_m must be finite");
    if (!(std::isfinite(c.table_half_size_m) && c.table_half_size_m > 0))
      throw InputError("scene: table_half_size_m must be finite and > 0");
  }
  for (std::size_t i = 0; i < c.scene_boxes.size(); ++i) {
    const NullBox& b = c.scene_boxes[i];
    if (!b.min_m.allFinite() || !b.max_m.allFinite() || (b.max_m.array() <= b.min_m.array()).any())
      throw InputError("scene: box " + std::to_string(i) + " needs finite min < max on every axis");
  }
}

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
  std::optional<HypothesisCloud> last_motion;  // held frames deliver it again, at their time
  std::map<std::string, std::unique_ptr<SimulatorGenerator>> simulators;  // by mesh path
  MortonGrid swept;  // voxels swept by the robot so far, at the null spacing
  ReportOnce reports;
  struct Extra {  // a generator that is not built in, after the slots
    std::string name;
    bool replace = false;
    std::unique_ptr<Generator> generator;
  };
  std::vector<Extra> extras;

  Impl(const RobotModel& r, const SensorModel& s, GeneratorSetConfig c)
      : robot(r), sensors(s), config(std::move(c)),
        arena(config.threads > 0 ? config.threads : tbb::task_arena::automatic), swept(config.null.config.spacing_m) {}
};

/// Each built-in generator's name and the source its clouds carry: the names a generator that is not
/// built in may not take.
static std::array<std::pair<const char*, const std::string*>, kSlots> builtin_sources(const GeneratorSetConfig& c) {
  return {{{"tactile", &c.tactile.config.source},
           {"force_torque", &c.force_torque.config.source},
           {"range", &c.range.config.source},
           {"finger_pose", &c.finger_pose.config.source},
           {"motion", &c.motion.config.source},
           {"simulator", &c.simulator.config.source},
           {"null", &c.null.config.source}}};
}

void GeneratorSetConfig::validate() const {
  if (threads < 0) throw InputError("threads must be >= 0 (0 = all cores)");
  if (!(joints_hold_s >= 0.0) || !std::isfinite(joints_hold_s))
    throw InputError("joints_hold_s must be finite and >= 0");
  // Every generator's source must be a distinct non-empty name: the integrator keys entries by it.
  const auto sources = builtin_sources(*this);
  for (std::size_t i = 0; i < std::size(sources); ++i) {
    if (sources[i].second->empty())
      throw InputError(std::string(sources[i].first) + " generator: source must not be empty");
    for (std::size_t j = 0; j < i; ++j)
      if (*sources[j].second == *sources[i].second)
        throw InputError(std::string(sources[i].first) + " and " + sources[j].first + " generators both use source '" +
                         *sources[i].second + "'");
  }
  for (std::size_t i = 0; i < registered.size(); ++i) {
    const std::string& name = registered[i].name;
    if (name.empty()) throw InputError("a registered generator's name must not be empty");
    for (const auto& [builtin, source] : sources)
      if (name == *source)
        throw InputError("generator '" + name + "' uses the source of the " + builtin + " generator");
    for (std::size_t j = 0; j < i; ++j)
      if (registered[j].name == name) throw InputError("generator '" + name + "' is configured twice");
  }
  // Each generator's own parameters, whether or not it is enabled or its sensor exists: a config
  // that cannot work is refused before the first frame, not when a sensor first reports.
  null.config.validate();  // first: its spacing is also the swept voxels' edge
  tactile.config.validate();
  force_torque.config.validate();
  validate_scene(*this);
  range.config.validate();
  finger_pose.config.validate();
  motion.config.validate();
  simulator.config.validate();
  for (std::size_t i = 0; i < null_boxes.size(); ++i) {
    const NullBox& b = null_boxes[i];
    if (!b.min_m.allFinite() || !b.max_m.allFinite() || (b.max_m.array() < b.min_m.array()).any())
      throw InputError("null generator: box " + std::to_string(i) + " needs finite min <= max on every axis");
  }
  try {  // all the boxes' samples together, when they are used: refused with the config, not at every frame
    if (null.enabled) (void)null_box_samples(null_boxes, null.config.spacing_m);
  } catch (const InputError& e) {
    throw InputError(std::string("null generator: ") + e.what());
  }
  if (!(std::isfinite(null_swept_margin_m) && null_swept_margin_m >= 0))
    throw InputError("null generator: swept_margin_m must be >= 0");
}

GeneratorSet::GeneratorSet(const RobotModel& robot, const SensorModel& sensors, GeneratorSetConfig config) {
  config.validate();
  // "The surface of the predicted hand" (§4.5.1): with a wrist sensor, the hand is what it carries.
  if (sensors.force_torque_link >= 0) {
    const std::vector<std::string> hand = robot.links_in_subtree(sensors.force_torque_link);
    if (config.motion.config.links.empty()) config.motion.config.links = hand;
    if (config.simulator.config.links.empty()) config.simulator.config.links = hand;
  }
  // Compliant joints are moved by contacts, not by the robot: the motion prediction holds them.
  if (config.motion.config.held_joints.empty())
    for (const int j : sensors.compliant_joints)
      config.motion.config.held_joints.push_back(robot.joints()[static_cast<std::size_t>(j)].name);
  impl_ = std::make_unique<Impl>(robot, sensors, std::move(config));
  Impl& m = *impl_;
  const GeneratorSetConfig& c = m.config;
  // Every generator is built now (and checks its links and joints against the robot), not at the first
  // frame that needs it.
  m.tactile.emplace(robot, sensors, c.tactile.config);
  if (sensors.force_torque_link >= 0) m.force_torque.emplace(robot, sensors, c.force_torque.config);
  m.table = build_scene(c);
  m.range.emplace(robot, m.table, c.range.config);
  m.finger_pose.emplace(robot, sensors.compliant_joints, c.finger_pose.config);
  m.motion.emplace(robot, c.motion.config);
  // The simulators are built at the first object pose (one per mesh); this one checks now what only
  // the robot can tell: the links, and the surface sampling of their spheres.
  SimulatorGenerator probe(robot, TriangleMesh::box({0.1, 0.1, 0.1}), c.simulator.config);
  for (const std::string& l : c.null_swept_links)
    if (robot.link_index(l) < 0) throw ModelError("null generator: no link '" + l + "' to sweep");
  for (const RegisteredGeneratorConfig& r : c.registered)
    if (r.enabled) {
      try {
        m.extras.push_back({r.name, r.replace, make_registered_generator(r.name, robot, sensors, r.options)});
      } catch (const InputError& e) {
        throw InputError("generators." + r.name + ": " + e.what());
      }
    }
}

void GeneratorSet::add_generator(const std::string& name, std::unique_ptr<Generator> generator, bool replace) {
  Impl& m = *impl_;
  if (name.empty()) throw InputError("a generator's name must not be empty");
  if (!generator) throw InputError("generator '" + name + "' is null");
  for (const auto& [builtin, source] : builtin_sources(m.config))
    if (*source == name)
      throw InputError("generator '" + name + "': the built-in " + builtin + " generator uses that source");
  for (const Impl::Extra& e : m.extras)
    if (e.name == name) throw InputError("generator '" + name + "' is in the set already");
  m.extras.push_back({name, replace, std::move(generator)});
}

GeneratorSet::~GeneratorSet() = default;
GeneratorSet::GeneratorSet(GeneratorSet&&) noexcept = default;
GeneratorSet& GeneratorSet::operator=(GeneratorSet&&) noexcept = default;
const GeneratorSetConfig& GeneratorSet::config() const { return impl_->config; }

void GeneratorSet::set_scene(const SceneUpdate& update) {
  Impl& m = *impl_;
  if (m.range_initialized)
    throw InputError(
        "a scene record after the range generator's first view: its occupancy grid was built in the scene it had "
        "(give the scene before the first points record, or in the run config's scene)");
  GeneratorSetConfig next = m.config;
  if (update.table) next.table = *update.table;
  if (update.table_height_m) next.table_height_m = *update.table_height_m;
  if (update.table_half_size_m) next.table_half_size_m = *update.table_half_size_m;
  if (update.boxes) next.scene_boxes = *update.boxes;
  validate_scene(next);
  Scene scene = build_scene(next);
  m.range.reset();  // it refers to the scene being replaced
  m.table = std::move(scene);
  m.range.emplace(m.robot, m.table, m.config.range.config);
  m.config = std::move(next);
}

GeneratedClouds GeneratorSet::generate(const SensorFrame& frame) {
  Impl& m = *impl_;
  const GeneratorSetConfig& c = m.config;
  const double t = frame.t_s;
  GeneratedClouds out;
  // A joint state of this frame, or one held from at most joints_hold_s ago (multi-rate sensors).
  const bool joints_fresh = frame.joints_updated || (t - frame.joints_t_s <= c.joints_hold_s);

  const bool run[kSlots] = {
      c.tactile.enabled && !frame.tactile.empty(),
      c.force_torque.enabled && frame.wrench.has_value(),
      c.range.enabled && frame.points.has_value(),
      c.finger_pose.enabled && joints_fresh && !m.sensors.compliant_joints.empty(),
      c.motion.enabled && (frame.joints_updated || (joints_fresh && m.last_motion.has_value())),
      c.simulator.enabled && frame.object.has_value(),
      c.null.enabled && (!c.null_boxes.empty() || c.null_swept),
  };
  // The generators that are not built in: on a frame with one of their inputs.
  const unsigned present = (frame.joints_updated ? kJointsInput : 0u) | (frame.wrench ? kWrenchInput : 0u) |
                           (!frame.tactile.empty() ? kTactileInput : 0u) | (frame.points ? kPointsInput : 0u) |
                           (frame.object ? kObjectInput : 0u) | kEveryFrame;
  std::vector<char> run_extra(m.extras.size());
  for (std::size_t e = 0; e < m.extras.size(); ++e) run_extra[e] = (m.extras[e].generator->inputs() & present) != 0;
  const bool any_extra = std::find(run_extra.begin(), run_extra.end(), 1) != run_extra.end();
  // Forward kinematics once for every generator that needs link poses, and whenever joints arrive so
  // that an unknown or missing joint is reported at once (each message once).
  LinkPoses poses;
  const bool sweep = run[kNull] && c.null_swept && frame.joints_updated;
  if (run[kTactile] || run[kForceTorque] || run[kRange] || run[kSimulator] || sweep || frame.joints_updated ||
      any_extra) {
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
  // The object's points in the root frame, once, for the range generator and the simulator's pose
  // refinement (which only reads them). Points in the camera frame need the camera's pose.
  const bool refine = run[kSimulator] && c.simulator.config.refine.enabled && frame.points.has_value();
  PointCloudSoA root;
  std::string points_error;
  if (run[kRange] || refine) {
    try {
      root = *frame.points;
      if (frame.points_in_camera_frame) {
        if (!m.sensors.camera) throw InputError("object points arrived but the sensor model has no depth_camera");
        const DepthCamera& camera = *m.sensors.camera;
        const Eigen::Isometry3d camera_pose = poses.at(static_cast<std::size_t>(camera.link)) * camera.pose;
        for (std::size_t i = 0; i < root.size(); ++i) {
          const Eigen::Vector3d p = camera_pose * Eigen::Vector3d(root.x[i], root.y[i], root.z[i]);
          root.x[i] = p.x(), root.y[i] = p.y(), root.z[i] = p.z();
        }
      }
    } catch (const std::exception& e) {  // the range generator fails with it; the simulator warns
      points_error = e.what();
    }
  }
  if (refine && !points_error.empty()) {
    const std::vector<std::string> warning{"simulator generator: pose not refined on the object points: " +
                                           points_error};
    for (std::string& w : m.reports.filter(warning)) out.warnings.push_back(std::move(w));
  }
  jobs[kRange] = [&] {
    if (!points_error.empty()) throw InputError(points_error);
    if (!m.sensors.camera) throw InputError("object points arrived but the sensor model has no depth_camera");
    const DepthCamera& camera = *m.sensors.camera;
    const Eigen::Isometry3d camera_pose = poses.at(static_cast<std::size_t>(camera.link)) * camera.pose;
    if (m.range_initialized) return m.range->generate(poses, root, t);
    m.range->initialize(camera_pose.translation(), root);  // step 1: the first cloud builds the OGM
    m.range_initialized = true;
    HypothesisCloud none;
    none.source = c.range.config.source;
    none.t_s = t;
    return none;
  };
  jobs[kFingerPose] = [&] {
    return m.finger_pose->generate(frame.joints, frame.hand_commanded || frame.hand_actuated, t);
  };
  jobs[kMotion] = [&] {
    if (!frame.joints_updated) {  // held: the prediction from the newest joint state stands
      HypothesisCloud again = *m.last_motion;
      again.t_s = t;
      return again;
    }
    m.last_motion.reset();  // a failure below leaves nothing stale to repeat on the held frames
    HypothesisCloud cloud = m.motion->generate(frame.joints, t);
    m.last_motion = cloud;
    return cloud;
  };
  jobs[kSimulator] = [&] {
    const std::string& mesh = c.simulator_mesh.empty() ? frame.object->mesh_path : c.simulator_mesh;
    if (mesh.empty())
      throw InputError("the object pose names no mesh: give the record a \"mesh\" or set generators.simulator.mesh");
    auto it = m.simulators.find(mesh);
    if (it == m.simulators.end())
      it = m.simulators
               .emplace(mesh,
                        std::make_unique<SimulatorGenerator>(m.robot, TriangleMesh::load(mesh), c.simulator.config))
               .first;
    return it->second->generate(poses, frame.object->pose, t, refine && points_error.empty() ? &root : nullptr);
  };
  jobs[kNull] = [&] {
    HypothesisCloud cloud = null_box_cloud(c.null_boxes, t, c.null.config);
    if (!c.null_swept) return cloud;
    if (sweep) {
      SphereCloud spheres;
      m.robot.spheres_in_root(poses, c.null_swept_links, spheres);
      sweep_spheres(spheres, c.null_swept_margin_m, m.swept);
    }
    cloud.reserve(cloud.size() + m.swept.size());
    for (const std::uint64_t code : m.swept.codes()) {
      const Eigen::Vector3d centre = m.swept.centre(code);
      cloud.push_back(centre.x(), centre.y(), centre.z(), 1.0);
    }
    return cloud;
  };

  // Each job touches only its own generator and slot, so they may run at once (seed §4.6.1: the
  // generators are independent processes); the slots keep the order fixed.
  std::vector<std::optional<HypothesisCloud>> extra_clouds(m.extras.size());
  std::vector<std::string> extra_errors(m.extras.size());
  const GeneratorContext context{m.robot, m.sensors, poses};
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
    for (std::size_t e = 0; e < m.extras.size(); ++e)
      if (run_extra[e])
        group.run([&, e] {
          try {
            extra_clouds[e] = m.extras[e].generator->generate(frame, context);
            extra_clouds[e]->source = m.extras[e].name;
            extra_clouds[e]->t_s = t;
          } catch (const std::exception& error) {  // this generator only, as a built-in's
            extra_clouds[e].reset();
            extra_errors[e] = error.what();
          }
        });
    group.wait();
  });
  if (run[kRange] && m.range)  // what made the range generator use less of its cloud, each once
    for (std::string& w : m.reports.filter(m.range->last_warnings())) out.warnings.push_back(std::move(w));
  const bool replace[kSlots] = {c.tactile.replace, c.force_torque.replace, c.range.replace, c.finger_pose.replace,
                                c.motion.replace,  c.simulator.replace,    c.null.replace};
  for (int s = 0; s < kSlots; ++s) {
    if (clouds[s]) clouds[s]->replace = replace[s], out.clouds.push_back(std::move(*clouds[s]));
    if (!errors[s].empty()) out.failures.push_back({name_of(kNames, static_cast<Slot>(s)), errors[s]});
  }
  for (std::size_t e = 0; e < m.extras.size(); ++e) {
    if (extra_clouds[e])
      extra_clouds[e]->replace = m.extras[e].replace, out.clouds.push_back(std::move(*extra_clouds[e]));
    if (!extra_errors[e].empty()) out.failures.push_back({m.extras[e].name, extra_errors[e]});
  }
  return out;
}

}  // namespace contactfuse
