// contactfuse — the seam for generators that are not built in: a class that says which inputs of a
// sensor frame it wants and turns a frame into a hypothesis cloud. It joins a GeneratorSet (and so
// `Pipeline` and the run job) without a change to the library, two ways:
//
//   register_generator("proximity", [](const RobotModel& robot, const SensorModel& sensors,
//                                      const GeneratorOptions& options) {
//     return std::make_unique<ProximityGenerator>(robot, options);   // options: its config section
//   });
//   // run.yml:  generators: {proximity: {enabled: true, replace: true, range_m: 0.05}}
//
//   generator_set.add_generator("proximity", std::make_unique<ProximityGenerator>(...));   // in code
//
// A registered generator is made for every run config that has its section (`enabled: false` turns it
// off); the section's other keys reach it as GeneratorOptions, strings as written, for it to read and
// check (throw InputError naming the key). It runs on a frame that has any of its inputs, after the
// built-in generators and concurrently with them (one call at a time per generator), and its cloud's
// source is its name. What it throws fails that frame only: GeneratedClouds::failures names it.
// examples/palm_band_generator/ is one, built against the installed package; Python's
// contactfuse.Pipeline(generators={name: callable}) wraps a Python function the same way.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "contactfuse/core/types.hpp"
#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/sensor_model.hpp"

namespace contactfuse {

/// What a generator reads of a SensorFrame; it runs on every frame that has one of them.
enum GeneratorInput : unsigned {
  kJointsInput = 1u << 0,  ///< frame.joints_updated: a joint state arrived
  kWrenchInput = 1u << 1,  ///< frame.wrench
  kTactileInput = 1u << 2,  ///< frame.tactile is not empty
  kPointsInput = 1u << 3,  ///< frame.points
  kObjectInput = 1u << 4,  ///< frame.object
  kEveryFrame = 1u << 5,  ///< every frame
};

/// What a frame holds, for Generator::runs_on.
struct FrameInputs {
  unsigned present = 0;  ///< GeneratorInput flags of the frame (kEveryFrame always)
  /// A joint state of this frame, or one held from at most GeneratorSetConfig::joints_hold_s ago.
  bool joints_fresh = false;
};

/// What the set has computed for the frame, shared by its generators.
struct GeneratorContext {
  const RobotModel& robot;
  const SensorModel& sensors;
  const LinkPoses& poses;  ///< every link's pose in the root frame at frame.joints (see reads_link_poses)
  /// frame.points in the root frame, computed once when a generator that runs asks for them
  /// (reads_points_in_root); null otherwise, or when they could not be placed: points_error says why.
  const PointCloudSoA* points_in_root = nullptr;
  std::string points_error;
};

/// The built-in generators (generator_set.hpp's table) implement this interface too: GeneratorSet
/// runs one list of them, built-ins first.
class Generator {
 public:
  virtual ~Generator() = default;
  /// GeneratorInput flags, or-ed.
  [[nodiscard]] virtual unsigned inputs() const = 0;
  /// Whether it runs on a frame with these inputs: by default, when the frame has one of inputs().
  [[nodiscard]] virtual bool runs_on(const FrameInputs& frame) const { return (inputs() & frame.present) != 0; }
  /// Whether it reads GeneratorContext::poses (forward kinematics is skipped on a frame no generator
  /// that runs reads them, unless a joint state arrived).
  [[nodiscard]] virtual bool reads_link_poses() const { return true; }
  /// Whether it reads GeneratorContext::points_in_root on this frame.
  [[nodiscard]] virtual bool reads_points_in_root(const SensorFrame& /*frame*/) const { return false; }
  /// The frame's cloud (its source is set to the generator's name). An empty cloud says "I looked
  /// and found nothing", which the integrator's frame rule counts as reporting.
  virtual HypothesisCloud generate(const SensorFrame& frame, const GeneratorContext& context) = 0;
  /// What made the last call use less of its input, for GeneratedClouds::warnings (each reported once).
  [[nodiscard]] virtual std::vector<std::string> take_warnings() { return {}; }
};

/// A generator's config section: every key but `enabled` and `replace`, its scalar value as written.
using GeneratorOptions = std::map<std::string, std::string>;
using GeneratorFactory =
    std::function<std::unique_ptr<Generator>(const RobotModel&, const SensorModel&, const GeneratorOptions&)>;

/// Adds a kind of generator under `name` (a config key under `generators:` and its clouds' source).
/// Throws InputError for an empty name, a built-in's, or one registered already. Thread-safe.
void register_generator(const std::string& name, GeneratorFactory factory);
/// Whether `name` is registered; the registered names, sorted.
[[nodiscard]] bool generator_registered(const std::string& name);
[[nodiscard]] std::vector<std::string> registered_generators();
/// The generator `name` makes from its section. Throws InputError when nobody registered it.
[[nodiscard]] std::unique_ptr<Generator> make_registered_generator(const std::string& name, const RobotModel& robot,
                                                                   const SensorModel& sensors,
                                                                   const GeneratorOptions& options);
/// The built-in generators' names (their config keys): no registered one may take them.
[[nodiscard]] const std::vector<std::string>& builtin_generators();

}  // namespace contactfuse
