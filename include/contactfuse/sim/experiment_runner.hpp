// contactfuse — the touch experiment end to end (seed §4.7.1): simulated touches, their sensor logs,
// every configuration of generators run on each log exactly as `contactfuse run` would, and the
// measures of Table 4.1.
//
//   ExperimentConfig config;                        objects, touches, seed, noise scale, threads
//   ExperimentResult r = run_experiment(model, objects, config, progress);
//   r.table (Table 4.1 rows), r.scores (per touch and configuration), r.logs (the sensor logs)
//
// A configuration is a set of enabled generators over the same run config (data/config/defaults.yml
// unless given): Tactile, Force, Range, All (the three), All+Simulator (the seed's five rows).
// Per touch the sensor log is written once (sim/sensor models, seeded by (seed, object, touch)), then
// each configuration's GeneratorSet and Integrator (contact tracking on) read it through
// generate_stream, the `run` job: what the experiment measures is what a user reproduces with
// `contactfuse experiment --write-logs DIR` and `contactfuse run`.
// Touches run in parallel in a TBB arena of `threads`; each touch is sequential and writes only its
// own result, so every output is identical for any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "contactfuse/io/run_config.hpp"
#include "contactfuse/model/scene.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/sim/experiment_metrics.hpp"
#include "contactfuse/sim/resting_pose.hpp"
#include "contactfuse/sim/touch_planner.hpp"

namespace contactfuse {

/// One row of the table: a name and the generators it enables (names as in the run config).
struct ExperimentConfiguration {
  std::string name;
  std::vector<std::string> generators;
  /// The seed's method where this project departs from it (use_seed_method).
  bool seed_method = false;
};
/// Sets the seed's method where this project's defaults depart from it: the force-torque generator
/// keeps both halves of the line of action (push_only off, §4.4.3); the range generator registers each
/// cloud onto the previous one, keeps the OGM where it was built, frees the robot's surface voxels
/// while the object is still and shares 1/n (§4.4.4), at the first implementation's T_max of 5 mm.
void use_seed_method(GeneratorSetConfig& generators);
/// The seed's five rows, All+Motion (this project's motion support), then Force, Range and All+Simulator
/// by the seed's method ("Force (seed)", …).
[[nodiscard]] std::vector<ExperimentConfiguration> seed_configurations();

/// An object of the experiment: a name (in the tables) and its mesh file (any pose: see resting_rule).
struct ExperimentObject {
  std::string name, mesh_path;
};

/// Errors of a real robot that the sensor models alone lack (the joint encoders' own bias is 0.5 mrad,
/// the camera's pose exact): each drawn once per run (a calibration, not jitter), on by default at the
/// size a calibrated lab robot has, so that the headline figures carry them; all zero reproduces the
/// exact-model experiment. Not multiplied by `--noise`. The touch plan holds the contact's friction and
/// whether the object is fixed (TouchPlanConfig).
struct ModelErrorConfig {
  /// σ [rad] of a zero offset per joint, added to every reading of that joint. 3 mrad (0.17°): a
  /// kinematically calibrated arm's residual (0.1–0.3°); 5 mm at the fingertip over the shipped arm.
  double joint_offset_rad = 0.003;
  /// σ per axis of the depth camera's extrinsic error: the points are logged in the root frame through
  /// the pose the robot believes, off from the true one by this translation [m] and rotation [rad]. A
  /// hand-eye calibration's residual: 5 mm and 5 mrad (0.3°).
  double camera_translation_m = 0.005;
  double camera_rotation_rad = 0.005;
  /// σ [m] of the difference between the robot's real surface and its sphere model: every sphere's
  /// centre (per axis) and radius of the *true* robot (the one that touches, occludes and makes the
  /// truth) is off by this, drawn once per run; the generators keep the nominal model. 1.5 mm: a
  /// sphere model fitted to a hand's meshes bulges and dents by a few millimetres. Radii stay ≥ half.
  double sphere_model_m = 0.0015;
  /// The F/T sensor also reads the hand's inertial load, −m·a of its centre of mass (hand_mass_kg of
  /// ForceTorqueModelConfig; a from the planned motion), uncompensated as on most arms: 1.3 N when
  /// the approach at 0.15 m/s slows to the push at first contact.
  bool hand_inertia = true;
  /// The depth camera's latency [s], rounded to whole frames of the log: the cloud logged at t shows
  /// the scene (and is segmented at the joints) of t − latency. 0.1 s: a Kinect-class camera's frame
  /// and driver delay (60–100 ms). The other streams' latencies are under a tenth of a frame at 10 Hz.
  double camera_latency_s = 0.1;
  void validate() const;  ///< throws InputError naming the field
  friend bool operator==(const ModelErrorConfig&, const ModelErrorConfig&) = default;
};

struct ExperimentConfig {
  int touches_per_object = 15;  ///< the seed's 43 touches over 3 objects, rounded up to 15 each
  std::uint64_t seed = 1;
  double noise_scale = 1.0;  ///< multiplies every sensor σ and fault probability (`--noise`)
  /// σ per axis [m] of the perceived object pose the simulator generator and the camera's crop box
  /// use: the true position plus one N(0, σ·noise_scale) error per axis and touch (a calibration
  /// error, not jitter). The seed's 2 cm (§4.7.1); `--pose-error`, in [0, 1].
  double pose_error_m = 0.02;
  int threads = 0;  ///< 0 = all cores
  TouchPlanConfig plan;
  /// Every object is first put in its resting pose by this rule (sim/resting_pose.hpp): on the table
  /// (z = 0), centre of mass at the plan's object_xy_m. The shipped objects keep their orientation.
  RestingRule resting_rule = RestingRule::kSettle;
  ModelErrorConfig errors;
  MetricsConfig metrics;
  RunConfig run;  ///< the generators' and integrator's parameters of every row
  std::vector<ExperimentConfiguration> configurations = seed_configurations();
  /// When set, the hypothesis space of touch `space_touch` (in planning order) under configuration
  /// `space_configuration`, at the end of its log, goes to PREFIX.ply and PREFIX.ot (io/space_export).
  std::string space_prefix;
  std::string space_configuration = "All+Simulator";
  std::size_t space_touch = 0;
  void validate() const;
};

struct ExperimentTouchLog {
  std::string object;
  int touch = 0;
  std::string log;  ///< the sensor log (docs/sensor_log.md), object meshes by absolute path
  std::vector<FrameTruth> truth;  ///< per frame
};

struct ExperimentResult {
  std::vector<TableRow> table;
  std::vector<TouchScore> scores;  ///< configuration-major, then object, then touch
  std::vector<ExperimentTouchLog> logs;
  std::size_t generator_failures = 0;  ///< generator runs that could not use their input
  /// Their messages (not the warnings), "CONFIGURATION: touch N of OBJECT:LINE: …", in touch and row
  /// order.
  std::vector<std::string> failure_messages;
  std::vector<RestingPose> resting_poses;  ///< per object, as given
  std::vector<std::string> notes;  ///< "OBJECT: …" where a resting pose needed a fallback
};

/// Called after each touch with (touches done, touches in all); from the caller's thread or a worker.
using ExperimentProgress = std::function<void(std::size_t, std::size_t)>;

[[nodiscard]] ExperimentResult run_experiment(const RobotDescription& model,
                                              const std::vector<ExperimentObject>& objects,
                                              const ExperimentConfig& config, const ExperimentProgress& progress = {});

}  // namespace contactfuse
