// The registry of generators that are not built in (generators/generator.hpp): name → factory, for
// run configs that name them. A process-wide table, guarded, filled before configs are read. The
// built-ins are builtin_generators.hpp's list.
#include <algorithm>
#include <mutex>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/generators/generator.hpp"
#include "generators/builtin_generators.hpp"

namespace contactfuse {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, GeneratorFactory> factories;
};

Registry& registry() {
  static Registry r;  // built on first use: registration may run from another file's static initializer
  return r;
}

}  // namespace

const std::vector<std::string>& builtin_generators() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> keys;
    for (const BuiltinSource& b : builtin_sources(GeneratorSetConfig{})) keys.emplace_back(b.name);
    return keys;
  }();
  return names;
}

void register_generator(const std::string& name, GeneratorFactory factory) {
  if (name.empty()) throw InputError("a generator's name must not be empty");
  const auto& builtins = builtin_generators();
  if (std::find(builtins.begin(), builtins.end(), name) != builtins.end())
    throw InputError("generator '" + name + "' is built in: give yours another name");
  if (!factory) throw InputError("generator '" + name + "' has no factory");
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  if (!r.factories.emplace(name, std::move(factory)).second)
    throw InputError("generator '" + name + "' is registered already");
}

bool generator_registered(const std::string& name) {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  return r.factories.count(name) > 0;
}

std::vector<std::string> registered_generators() {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, factory] : r.factories) names.push_back(name);
  return names;
}

std::unique_ptr<Generator> make_registered_generator(const std::string& name, const RobotModel& robot,
                                                     const SensorModel& sensors, const GeneratorOptions& options) {
  GeneratorFactory factory;
  {
    Registry& r = registry();
    const std::lock_guard lock(r.mutex);
    const auto it = r.factories.find(name);
    if (it == r.factories.end()) throw InputError("generator '" + name + "' is not registered");
    factory = it->second;
  }
  std::unique_ptr<Generator> generator = factory(robot, sensors, options);
  if (!generator) throw InputError("generator '" + name + "': its factory made nothing");
  return generator;
}

}  // namespace contactfuse
