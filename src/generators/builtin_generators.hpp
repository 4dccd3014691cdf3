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

/// A built-in kind of generator: its config key, its slot in a GeneratorSetConfig and its factory.
/// builtin_kinds() is the one table of them, in generator_set.hpp's order: the set builds its
/// built-ins from it, and the names, the sources' check and enable_only() read it.
struct BuiltinKind {
  /// What a slot says: its switches and the source its clouds carry.
  struct Slot {
    bool enabled, replace;
    const std::string* source;
  };
  const char* name;
  Slot (*slot)(const GeneratorSetConfig& config);
  bool* (*enabled)(GeneratorSetConfig& config);  ///< the slot's switch, to set
  /// Makes it from its slot (`config` validated and completed); checks links and parameters now.
  std::unique_ptr<Generator> (*make)(const RobotModel& robot, const SensorModel& sensors,
                                     const GeneratorSetConfig& config);
};
[[nodiscard]] const std::vector<BuiltinKind>& builtin_kinds();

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
