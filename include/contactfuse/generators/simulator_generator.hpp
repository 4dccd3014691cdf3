// contactfuse — the simulator-prediction support generator (seed §4.5.2).
//
//   SimulatorGenerator sim(robot, object_mesh, config);
//   HypothesisCloud cloud = sim.generate(poses, perceived_object_pose, t_s);
//
// Where the robot's sphere model meets the object at its perceived pose, contacts are predicted: the
// surface samples of the chosen links that lie within `contact_tolerance_m` of the object's surface
// (Embree closest-point queries) become support hypotheses with a constant likelihood (0.5). The
// seed's experiment perturbs the perceived pose with Gaussian noise (σ = 2 cm); `pose_noise_m` does
// that with a seeded generator, so a run is reproducible. Given the camera's cloud of the object,
// the perceived pose is first refined on it (generators/pose_refinement.hpp, not in the seed): the
// correction found is kept, in the object's frame relative to the pose as given, and applied to later
// poses (then without `pose_noise_m`, the error it corrects) until a later refinement is accepted.
// Lifetime: the RobotModel must outlive the generator (held by reference). Move-only (it owns the
// object's Embree scene); a moved-from one may only be assigned to or destroyed.
// Thread-safety: generate() advances the noise generator; one stream per object.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "contactfuse/generators/pose_refinement.hpp"
#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/scene.hpp"
#include "contactfuse/core/types.hpp"

namespace contactfuse {

struct SimulatorGeneratorConfig {
  std::string source = "simulator";  ///< the clouds' source id, non-empty
  double likelihood = 0.5;  ///< Eq. 4.3, in [0, 1]; the seed's value (§4.5.2)
  /// Robot surface this close to the object counts as touching [m], > 0. First implementation's
  /// value, not yet tuned.
  double contact_tolerance_m = 0.004;
  double spacing_m = 0.003;  ///< robot surface sample spacing [m], ≥ 1e-4
  double pose_noise_m = 0.0;  ///< σ of Gaussian noise on the perceived position [m], ≥ 0 (seed experiment: 0.02)
  std::uint64_t noise_seed = 1;  ///< seed of the noise generator: a run is reproducible
  std::vector<std::string> links;  ///< links that can touch (e.g. the hand); empty = all
  /// Refining the perceived pose on the object's cloud; `enabled` false is the seed. Measured in
  /// docs/experiment.md.
  ObjectPoseRefinementConfig refine;

  /// Throws InputError naming the first bad field (links are checked against the robot by the
  /// generator's constructor, which calls this).
  void validate() const;
  friend bool operator==(const SimulatorGeneratorConfig&, const SimulatorGeneratorConfig&) = default;
};

class SimulatorGenerator {
 public:
  /// The mesh is in the object's own frame. Throws SceneError for a mesh without faces, InputError
  /// for a bad config (SimulatorGeneratorConfig::validate), ModelError for an unknown link.
  SimulatorGenerator(const RobotModel& robot, const TriangleMesh& object, SimulatorGeneratorConfig config = {});
  ~SimulatorGenerator();
  SimulatorGenerator(SimulatorGenerator&&) noexcept;
  SimulatorGenerator& operator=(SimulatorGenerator&&) noexcept;

  /// `object_cloud_root`: the camera's points of the object this frame (root frame), or null. With
  /// refinement enabled, the pose (after `pose_noise_m`) is refined on it first.
  [[nodiscard]] HypothesisCloud generate(const LinkPoses& poses, const Eigen::Isometry3d& object_pose, double t_s,
                                         const PointCloudSoA* object_cloud_root = nullptr);
  /// The last refinement tried (default-constructed before any).
  [[nodiscard]] const ObjectPoseRefinement& last_refinement() const;
  /// The pose the last generate() predicted with.
  [[nodiscard]] const Eigen::Isometry3d& last_pose() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace contactfuse
