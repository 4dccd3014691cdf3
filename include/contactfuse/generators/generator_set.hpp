// contactfuse — every generator of one robot behind one call: a sensor frame in, hypothesis
// clouds out, in the form Integrator::add_cloud and `contactfuse fuse` take.
//
//   GeneratorSet generators(robot, sensors, config);   which generators run, their parameters, threads
//   GeneratedClouds out = generators.generate(frame);   clouds in a fixed order, and what went wrong
//   for (const HypothesisCloud& c : out.clouds) integrator.add_cloud(c);
//
// A generator runs on a frame when it is enabled and its input is in the frame:
//   tactile       frame.tactile is not empty                       (§4.4.2)
//   force_torque  frame.wrench                                     (§4.4.3)
//   range         frame.points; the first cloud initialises its OGM (§4.4.4)
//   finger_pose   frame.joints_updated, and the sensors name compliant joints (§4.4.5)
//   motion        frame.joints_updated                             (§4.5.1)
//   simulator     frame.object                                     (§4.5.2)
//   null          config.null_boxes is not empty, or null_swept: every frame (§4.2.1)
// (finger_pose and motion also on frames that hold a joint state: joints_hold_s) and then the
// generators that are not built in (registered ones a run config names, and those given to
// add_generator()), on frames with one of their inputs. All of them are Generators
// (generators/generator.hpp); the built-ins are src/generators/builtin_generators.cpp.
// The scene (a table plane and static boxes) comes from the config, or from set_scene() before the
// range generator's first view (a log's `scene` record).
// Every generator that runs delivers a cloud, empty when it finds nothing (and none when it fails):
// that is what tells the integrator's frame rule the source has reported. With a force-torque sensor,
// motion and simulator cover the hand (the links the sensor carries) unless their `links` are given.
//
// Thread-safety: one thread at a time per GeneratorSet (the stateful generators keep their history).
// The generators of one frame run concurrently in a private TBB arena of `threads` threads; each is
// deterministic and the clouds come back in the order above, so results never depend on the thread count.
// Lifetime: the RobotModel and SensorModel must outlive the set.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "contactfuse/generators/force_torque_generator.hpp"
#include "contactfuse/generators/generator.hpp"
#include "contactfuse/generators/range_generator.hpp"
#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/generators/simulator_generator.hpp"
#include "contactfuse/generators/surface_generators.hpp"
#include "contactfuse/generators/tactile_generator.hpp"

namespace contactfuse {

/// A generator's switch and parameters.
template <class Config>
struct GeneratorSlot {
  bool enabled = true;  ///< runs whenever its input is in a frame
  /// Its clouds carry "replace": each removes the generator's earlier entries (fusion rule 7), so its
  /// newest cloud is its whole belief. Off by default (the seed's method): see docs/experiment.md.
  bool replace = false;
  Config config;
  friend bool operator==(const GeneratorSlot&, const GeneratorSlot&) = default;
};

/// A generator of the registry (generators/generator.hpp), from a run config's `generators: {NAME: …}`.
struct RegisteredGeneratorConfig {
  std::string name;  ///< its registered name: its config key and its clouds' source
  bool enabled = true;
  bool replace = false;  ///< as GeneratorSlot::replace
  GeneratorOptions options;  ///< the section's other keys
  friend bool operator==(const RegisteredGeneratorConfig&, const RegisteredGeneratorConfig&) = default;
};

struct GeneratorSetConfig {
  GeneratorSlot<TactileGeneratorConfig> tactile;
  /// The single-contact generators' clouds replace their earlier ones (not in the seed, which let them
  /// expire): a wrench explains one contact, the latest; a transient (the hand's inertia at first
  /// contact, a bias step) no longer stays a contact for the timeout. Measured on the touch experiment,
  /// seeds 1–3 with the model errors: All's false contacts at the hold 52 → 9 on seed 1 (docs/experiment.md).
  GeneratorSlot<ForceTorqueGeneratorConfig> force_torque{true, true, {}};
  GeneratorSlot<RangeGeneratorConfig> range{true, true, {}};
  GeneratorSlot<FingerPoseConfig> finger_pose;
  /// A one-step prediction is superseded by the next one: its clouds replace (docs/experiment.md).
  GeneratorSlot<MotionEstimationConfig> motion{true, true, {}};
  GeneratorSlot<SimulatorGeneratorConfig> simulator;
  GeneratorSlot<NullBoxConfig> null;
  std::vector<NullBox> null_boxes;  ///< world boxes where no contact can be [m]
  /// Also null: the space the robot has swept. A voxel (null.spacing_m) whose centre was deeper than
  /// null_swept_margin_m inside the robot's spheres at any joint state so far cannot hold an object
  /// (objects are assumed to move only when touched, as the range generator assumes).
  bool null_swept = false;
  /// Depth inside the sphere model that counts as swept [m], ≥ 0. First implementation's value, not
  /// yet tuned.
  double null_swept_margin_m = 0.01;
  std::vector<std::string> null_swept_links;  ///< links that sweep; empty = all
  std::string simulator_mesh;  ///< OBJ of the object; empty = the mesh the object record names
  bool table = true;  ///< the range generator's occlusion rays stop at a table plane
  double table_height_m = 0.0;  ///< z of the table plane in the root frame [m], finite
  double table_half_size_m = 2.0;  ///< its half extent along x and y [m], > 0
  /// Static boxes of the scene that are not the object (a shelf, a fixture; corners in the root frame
  /// [m], min < max on every axis): the range generator's occlusion rays (the object's hidden part,
  /// when its grid is built) stop at them as at the table. Not null space: the robot may touch them.
  std::vector<NullBox> scene_boxes;
  int threads = 0;  ///< generators run in parallel on this many threads, ≥ 0; 0 = all cores
  /// Multi-rate sensors: on a sensor frame without a joint state, the generators that need joints
  /// (finger_pose, motion) still deliver, from the newest joint state if it is at most this old [s],
  /// ≥ 0: finger_pose on the held joints, motion its last prediction again. So a 100 Hz wrench
  /// stream with 10 Hz joints gives a frame every wrench, not every joint state. Older joints: they
  /// wait for the next joint state (and are detached once silent past the timeout). 0.5 s is half
  /// the integrator's default timeout, chosen on reasoning (a joint stream silent for longer has
  /// stalled), not measured.
  double joints_hold_s = 0.5;
  /// Generators of the registry, in config order; they run after the built-ins.
  std::vector<RegisteredGeneratorConfig> registered;

  /// Throws InputError naming the first bad field, the generator's included: threads, the sources
  /// (non-empty and distinct), every generator's config (its validate()), the table, the null boxes
  /// (finite, min ≤ max) and the swept margin. Links and meshes are checked against the robot by
  /// GeneratorSet's constructor, which calls this first.
  void validate() const;
  friend bool operator==(const GeneratorSetConfig&, const GeneratorSetConfig&) = default;
};

/// Turns on exactly the generators named, every other one off: built-ins by their config keys
/// (generator_set.hpp's table), registered ones by their names (generators/generator.hpp; one the
/// config has no section for gets a section with no options). Throws InputError for a name that is
/// neither, and changes nothing then. E.g. {"force_torque", "tactile"}: the experiment's rows.
void enable_only(GeneratorSetConfig& config, const std::vector<std::string>& names);

/// A sensor log's `scene` record (docs/sensor_log.md): the config's scene, carried by the log. Each
/// field given replaces the config's; a field left out keeps it.
struct SceneUpdate {
  std::optional<bool> table;
  std::optional<double> table_height_m, table_half_size_m;
  std::optional<std::vector<NullBox>> boxes;  ///< replaces scene_boxes as a whole
};

struct GeneratorFailure {
  std::string generator;  ///< "tactile", "range", … (the config key)
  std::string message;
};

struct GeneratedClouds {
  std::vector<HypothesisCloud> clouds;  ///< in the order of the table above
  std::vector<GeneratorFailure> failures;  ///< generators that could not use this frame's input
  std::vector<std::string> warnings;  ///< kinematics reports (missing or clamped joints), each once
};

class GeneratorSet {
 public:
  /// Throws ModelError or InputError naming the generator and the bad parameter.
  GeneratorSet(const RobotModel& robot, const SensorModel& sensors, GeneratorSetConfig config = {});
  ~GeneratorSet();
  GeneratorSet(GeneratorSet&&) noexcept;
  GeneratorSet& operator=(GeneratorSet&&) noexcept;

  /// Runs the generators whose input is in `frame`. A generator that throws on its input is listed in
  /// failures and delivers nothing; the others are unaffected.
  [[nodiscard]] GeneratedClouds generate(const SensorFrame& frame);

  /// Adds a generator that is not built in (generators/generator.hpp) under `name`, its clouds'
  /// source, after the built-ins and the config's registered ones. Throws InputError for an empty
  /// name or one a generator of the set uses already.
  void add_generator(const std::string& name, std::unique_ptr<Generator> generator, bool replace = false);

  /// Replaces the scene (config().table… and scene_boxes) by what `update` gives. Only before the
  /// range generator's first view: after it, and for a bad value, throws InputError and changes nothing.
  void set_scene(const SceneUpdate& update);

  [[nodiscard]] const GeneratorSetConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace contactfuse
