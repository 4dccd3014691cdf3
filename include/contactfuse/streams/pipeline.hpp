// contactfuse — the whole method online, one sensor frame at a time: a robot's readings in, the
// generators (§4.4–4.5), fusion (Eq. 4.14) and condensation (§4.6) inside, frames of contacts out.
// What `contactfuse run` does to a sensor log, for a robot's control loop:
//
//   Pipeline pipeline = Pipeline::from_folder("data/robot", load_run_config("run.yml"));
//   SensorReadings r;                      // this cycle's readings
//   r.t_s = 12.34;
//   r.joints = {{"arm_joint_1", 0.82}, …};  // the joints that changed (all of them, the first time)
//   r.wrench = Wrench{force_n, torque_nm};
//   PipelineStep out = pipeline.step(r);
//   for (const Frame& f : out.frames) use(f.contacts, f.events);
//
// A step is one sensor frame (the records of one "t" in a sensor log, docs/sensor_log.md): joint
// values and the hand flags carry over from step to step, the other readings belong to their step.
// Times must not go backwards. Each step's clouds are fused in the generators' order, and every frame
// they complete is returned, so the frames over a log are what `run` writes for it, byte for byte
// (tests/python: the shipped logs through cf.Pipeline). Sources are declared before their first cloud
// and detached once silent for the integrator's timeout, as in `run`.
//
// Errors: bad readings (time backwards, a second wrench…) throw InputError and change nothing; a
// generator that cannot use its input, or a cloud that cannot be fused, is a failure in the step's
// result, and the next step goes on. Thread-safety: one step at a time; the stages run in parallel
// inside (RunConfig's thread counts).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "contactfuse/core/integrator.hpp"
#include "contactfuse/generators/generator_set.hpp"
#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/io/run_config.hpp"
#include "contactfuse/model/sensor_model.hpp"

namespace contactfuse {

/// One step's readings. What is not given is not there this time, except the robot's state: the
/// joints and hand flags given once hold until given again.
struct SensorReadings {
  double t_s = 0.0;  ///< [s], finite, not before the previous step's
  JointValues joints;  ///< joint name → value [rad or m]; empty: no joint state this step
  std::optional<bool> hand_commanded, hand_actuated;
  std::optional<Wrench> wrench;  ///< in the force-torque sensor's frame
  std::vector<TactileReading> tactile;  ///< at most one reading per pad
  std::optional<PointCloudSoA> points;  ///< segmented object points [m]
  bool points_in_camera_frame = true;  ///< false: `points` are in the root frame
  std::optional<ObjectPose> object;  ///< the perceived object pose (and its mesh)
};

/// The object pose of a position [m] and an orientation quaternion [qx, qy, qz, qw], as a sensor
/// log's object_pose record gives them: the quaternion's norm must be within 0.01 of 1 (InputError
/// otherwise), and it is normalised. For the C and Python steps, which take the pose that way.
[[nodiscard]] ObjectPose object_pose(const Eigen::Vector3d& position_m, const Eigen::Vector4d& orientation_xyzw,
                                     std::string mesh_path = {});

/// A cloud the integrator refused (a point off the grid, out of memory): nothing of it was fused.
struct FusionFailure {
  std::string source;
  double t_s = 0.0;
  std::string message;
};

struct PipelineStep {
  std::vector<Frame> frames;  ///< the frames this step's clouds completed, in order
  std::size_t clouds = 0;  ///< clouds the generators gave
  std::vector<std::string> warnings;  ///< kinematics reports (missing or clamped joints), each once a run
  std::vector<GeneratorFailure> failures;  ///< generators that could not use this step's input
  std::vector<FusionFailure> fusion_failures;
};

class Pipeline {
 public:
  /// Throws ModelError or InputError (the config's first bad field, a generator's bad parameter).
  Pipeline(RobotDescription robot, RunConfig config = {});
  /// DIR/robot.urdf, DIR/spheres.yml and DIR/sensors.yml, as `run --robot DIR`.
  [[nodiscard]] static Pipeline from_folder(const std::string& robot_dir, RunConfig config = {});
  ~Pipeline();
  Pipeline(Pipeline&&) noexcept;
  Pipeline& operator=(Pipeline&&) noexcept;

  /// One sensor frame. Throws InputError for readings that cannot be a step (nothing changed then).
  PipelineStep step(SensorReadings readings);
  /// One sensor frame given whole, the robot's state included (a log reader keeps that state itself).
  PipelineStep step_frame(const SensorFrame& frame);
  /// A sensor log's `scene` record: the table and the static boxes the generators know of.
  void set_scene(const SceneUpdate& scene);
  /// A generator that is not built in (generators/generator.hpp) joins the others: GeneratorSet's.
  void add_generator(const std::string& name, std::unique_ptr<Generator> generator, bool replace = false);

  [[nodiscard]] const RobotDescription& robot() const;
  [[nodiscard]] const RunConfig& config() const;
  [[nodiscard]] const Integrator& integrator() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace contactfuse
