// contactfuse — the one YAML file that configures `contactfuse generate` and `run`:
// which generators run, their parameters, the integrator and the scene. Every key is optional; a
// missing key keeps the default of the C++ config structs, listed in data/config/defaults.yml.
//
//   threads: 0                                   parallel threads, 0 = all cores
//   integrator: {voxel_size_m, timeout_s, method, threshold,
//                tracking: {enabled, track_radius_m, end_after_frames, move_threshold_m}}
//   scene: {table, table_height_m, table_half_size_m, boxes: [{min: [x, y, z], max: [x, y, z]}]}
//   generators:
//     tactile | force_torque | range | finger_pose | motion | simulator | null:
//       {enabled: true, source: NAME, <the generator's parameters>}
//     null: {…, boxes: [{min: [x, y, z], max: [x, y, z]}], swept, swept_margin_m, swept_links}
//     simulator: {…, mesh: FILE}                  relative paths are relative to the config file
//
// Errors: ConfigError "FILE:LINE: what" for an unreadable file, malformed YAML, an unknown key (a
// misspelt key is never ignored), or a value of the wrong type. Ranges are not checked on loading:
// RunConfig::validate() checks them (InputError), as do the components built from the config
// (Integrator, GeneratorSet). Thread-safety: pure.
#pragma once

#include <string>

#include "contactfuse/generators/generator_set.hpp"
#include "contactfuse/core/integrator.hpp"

namespace contactfuse {

/// The run config's condensation merge radius [m] (data/config/defaults.yml): chosen on the touch
/// experiment, seeds 1–3 with the model errors (docs/experiment.md). The core's own default stays the
/// seed's 0, so `fuse` and the C API condense as before unless asked.
inline constexpr double kRunMergeRadiusM = 0.03;

struct RunConfig {
  IntegratorConfig integrator = [] {
    IntegratorConfig c;
    c.condensation.merge_radius_m = kRunMergeRadiusM;
    return c;
  }();
  GeneratorSetConfig generators;

  /// Throws InputError naming the first bad field: the integrator's, then the generators'.
  void validate() const;
  friend bool operator==(const RunConfig&, const RunConfig&) = default;
};

[[nodiscard]] RunConfig load_run_config(const std::string& path);

}  // namespace contactfuse
