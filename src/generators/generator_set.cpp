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

#include "generators/builtin_generators.hpp"
#include "util/report_once.hpp"

namespace contactfuse {
namespace {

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

}  // namespace

struct GeneratorSet::Impl {
  const RobotModel& robot;
  const SensorModel& sensors;
  GeneratorSetConfig config;
  tbb::task_arena arena;
  struct Member {
    std::string name;  // its config key: what failures name, and an added generator's source
    bool enabled = true;
    bool replace = false;
    bool builtin = false;  // a built-in sets its clouds' source and time itself
    std::unique_ptr<Generator> generator;
  };
  std::vector<Member> members;  // the built-ins in the header's order, then the others: the clouds' order
  std::size_t range = 0;  // the range built-in's member, which set_scene replaces
  ReportOnce reports;
  // Each frame's per-generator results, kept between frames so that a frame allocates none of them.
  std::vector<char> run;
  std::vector<std::optional<HypothesisCloud>> clouds;
  std::vector<std::optional<std::string>> errors;
  std::vector<std::vector<std::string>> warnings;

  Impl(const RobotModel& r, const SensorModel& s, GeneratorSetConfig c)
      : robot(r), sensors(s), config(std::move(c)),
        arena(config.threads > 0 ? config.threads : tbb::task_arena::automatic) {}
};

void enable_only(GeneratorSetConfig& config, const std::vector<std::string>& names) {
  GeneratorSetConfig next = config;
  for (const BuiltinKind& k : builtin_kinds()) *k.enabled(next) = false;
  for (RegisteredGeneratorConfig& r : next.registered) r.enabled = false;
  for (const std::string& name : names) {
    const auto& kinds = builtin_kinds();
    const auto builtin = std::find_if(kinds.begin(), kinds.end(), [&](const BuiltinKind& k) { return name == k.name; });
    if (builtin != kinds.end()) {
      *builtin->enabled(next) = true;
      continue;
    }
    const auto section = std::find_if(next.registered.begin(), next.registered.end(),
                                      [&](const RegisteredGeneratorConfig& r) { return r.name == name; });
    if (section != next.registered.end()) {
      section->enabled = true;
    } else if (generator_registered(name)) {
      next.registered.push_back({name, true, false, {}});
    } else {
      std::string known;
      for (const BuiltinKind& k : kinds) known += (known.empty() ? "" : ", ") + std::string(k.name);
      throw InputError("no generator '" + name + "': the built-in ones are " + known +
                       ", and no generator of that name is registered");
    }
  }
  config = std::move(next);
}

void GeneratorSetConfig::validate() const {
  if (threads < 0) throw InputError("threads must be >= 0 (0 = all cores)");
  if (!(joints_hold_s >= 0.0) || !std::isfinite(joints_hold_s))
    throw InputError("joints_hold_s must be finite and >= 0");
  // Every generator's source must be a distinct non-empty name: the integrator keys entries by it.
  const std::vector<BuiltinSource> sources = builtin_sources(*this);
  for (std::size_t i = 0; i < sources.size(); ++i) {
    if (sources[i].source->empty())
      throw InputError(std::string(sources[i].name) + " generator: source must not be empty");
    for (std::size_t j = 0; j < i; ++j)
      if (*sources[j].source == *sources[i].source)
        throw InputError(std::string(sources[i].name) + " and " + sources[j].name + " generators both use source '" +
                         *sources[i].source + "'");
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
  for (BuiltinGenerator& b : make_builtin_generators(robot, sensors, c)) {
    if (b.name == std::string("range")) m.range = m.members.size();
    m.members.push_back({b.name, b.enabled, b.replace, true, std::move(b.generator)});
  }
  for (const RegisteredGeneratorConfig& r : c.registered)
    if (r.enabled) {
      try {
        m.members.push_back(
            {r.name, true, r.replace, false, make_registered_generator(r.name, robot, sensors, r.options)});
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
  for (const Impl::Member& e : m.members)
    if (!e.builtin && e.name == name) throw InputError("generator '" + name + "' is in the set already");
  m.members.push_back({name, true, replace, false, std::move(generator)});
}

GeneratorSet::~GeneratorSet() = default;
GeneratorSet::GeneratorSet(GeneratorSet&&) noexcept = default;
GeneratorSet& GeneratorSet::operator=(GeneratorSet&&) noexcept = default;
const GeneratorSetConfig& GeneratorSet::config() const { return impl_->config; }

void GeneratorSet::set_scene(const SceneUpdate& update) {
  Impl& m = *impl_;
  if (range_has_first_view(*m.members[m.range].generator))
    throw InputError(
        "a scene record after the range generator's first view: its occupancy grid was built in the scene it had "
        "(give the scene before the first points record, or in the run config's scene)");
  GeneratorSetConfig next = m.config;
  if (update.table) next.table = *update.table;
  if (update.table_height_m) next.table_height_m = *update.table_height_m;
  if (update.table_half_size_m) next.table_half_size_m = *update.table_half_size_m;
  if (update.boxes) next.scene_boxes = *update.boxes;
  validate_scene(next);
  m.members[m.range].generator = make_range_generator(m.robot, m.sensors, next);  // built first: strong guarantee
  m.config = std::move(next);
}

GeneratedClouds GeneratorSet::generate(const SensorFrame& frame) {
  Impl& m = *impl_;
  const double t = frame.t_s;
  GeneratedClouds out;
  FrameInputs inputs;
  inputs.present = (frame.joints_updated ? kJointsInput : 0u) | (frame.wrench ? kWrenchInput : 0u) |
                   (!frame.tactile.empty() ? kTactileInput : 0u) | (frame.points ? kPointsInput : 0u) |
                   (frame.object ? kObjectInput : 0u) | kEveryFrame;
  // A joint state of this frame, or one held from at most joints_hold_s ago (multi-rate sensors).
  inputs.joints_fresh = frame.joints_updated || (t - frame.joints_t_s <= m.config.joints_hold_s);
  const std::size_t n = m.members.size();
  std::vector<char>& run = m.run;
  run.assign(n, 0);
  bool kinematics = frame.joints_updated, points = false;
  for (std::size_t i = 0; i < n; ++i) {
    const Generator& g = *m.members[i].generator;
    run[i] = m.members[i].enabled && g.runs_on(inputs);
    if (!run[i]) continue;
    kinematics = kinematics || g.reads_link_poses();
    points = points || g.reads_points_in_root(frame);
  }
  // Forward kinematics once for every generator that reads link poses, and whenever joints arrive so
  // that an unknown or missing joint is reported at once (each message once).
  LinkPoses poses;
  if (kinematics) {
    std::vector<std::string> report;
    poses = m.robot.forward_kinematics(frame.joints, &report);
    out.warnings = m.reports.filter(report);
  }
  GeneratorContext context{m.robot, m.sensors, poses, nullptr, {}};
  // The object's points in the root frame, once, for the range generator and the simulator's pose
  // refinement (which only read them). Points in the camera frame need the camera's pose.
  PointCloudSoA root;
  if (points && frame.points) {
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
      context.points_in_root = &root;
    } catch (const std::exception& e) {  // the range generator fails with it; the simulator warns
      context.points_error = e.what();
    }
  }

  // Each generator touches only its own state and slot, so they may run at once (seed §4.6.1: the
  // generators are independent processes); the slots keep the order fixed.
  auto& clouds = m.clouds;
  auto& errors = m.errors;
  auto& warnings = m.warnings;
  clouds.assign(n, std::nullopt), errors.assign(n, std::nullopt), warnings.assign(n, {});
  m.arena.execute([&] {
    tbb::task_group group;
    for (std::size_t i = 0; i < n; ++i)
      if (run[i])
        group.run([&, i] {
          Impl::Member& member = m.members[i];
          try {
            clouds[i] = member.generator->generate(frame, context);
            if (!member.builtin) clouds[i]->source = member.name, clouds[i]->t_s = t;
          } catch (const std::exception& e) {  // InputError, ModelError, SceneError, bad_alloc: this generator only
            clouds[i].reset();
            errors[i] = e.what();
          }
          try {
            warnings[i] = member.generator->take_warnings();
          } catch (const std::exception& e) {
            const std::string why = std::string("its warnings: ") + e.what();
            errors[i] = errors[i] ? *errors[i] + "; " + why : why;
          }
        });
    group.wait();
  });
  for (std::size_t i = 0; i < n; ++i)  // what made a generator use less of its input, each once
    for (std::string& w : m.reports.filter(warnings[i])) out.warnings.push_back(std::move(w));
  for (std::size_t i = 0; i < n; ++i) {
    if (clouds[i]) clouds[i]->replace = m.members[i].replace, out.clouds.push_back(std::move(*clouds[i]));
    if (errors[i]) out.failures.push_back({m.members[i].name, *errors[i]});
  }
  return out;
}

}  // namespace contactfuse
