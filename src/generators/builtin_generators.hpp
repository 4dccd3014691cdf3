// The seven built-in generators behind the Generator interface (generators/generator.hpp), in the
// order of generator_set.hpp's table: the one list GeneratorSet runs, its config's typed sections
// read by name. Private to the generators layer.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "contactfuse/generators/generator_set.hpp"

namespace contactfuse {

/// A built-in generator as the set runs it: its config key, its slot's switches, the generator.
struct BuiltinGenerator {
  std::string name;  ///< "tactile", "force_torque", … (the config key, and what failures name)
  bool enabled = true;
  bool replace = false;
  std::unique_ptr<Generator> generator;
};

/// A built-in's config key and the source its clouds carry (the names no other generator may take).
struct BuiltinSource {
  const char* name;
  const std::string* source;
};
[[nodiscard]] std::vector<BuiltinSource> builtin_sources(const GeneratorSetConfig& config);

/// Builds every built-in (each checks its links, joints and parameters against the robot now, not at
/// the first frame that needs it), in table order. `config` has been validated and completed.
[[nodiscard]] std::vector<BuiltinGenerator> make_builtin_generators(const RobotModel& robot, const SensorModel& sensors,
                                                                    const GeneratorSetConfig& config);

/// The range generator of `config`, in the scene it gives (table plane and static boxes): for
/// GeneratorSet::set_scene. Whether a range generator has seen its first view (its OGM is built).
[[nodiscard]] std::unique_ptr<Generator> make_range_generator(const RobotModel& robot, const SensorModel& sensors,
                                                              const GeneratorSetConfig& config);
[[nodiscard]] bool range_has_first_view(const Generator& range);

}  // namespace contactfuse
