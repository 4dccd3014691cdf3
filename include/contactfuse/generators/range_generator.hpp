// contactfuse — the range-sensor hypotheses generator (seed §4.4.4, Fig. 4.6).
//
//   RangeGenerator range(robot, scene, config);         scene: the table (and other static geometry)
//   range.initialize(camera_origin, object_points);     1. OGM by ray casting (seen 1, occluded 0.5)
//   HypothesisCloud c = range.generate(poses, object_points, t_s);
//                                                       2. OGM update with the virtual contact sensor
//                                                          (Eq. 4.10) and Bayes (Eq. 4.11);
//                                                       3. object motion by ICP against the reference
//                                                          cloud (`motion_reference`);
//                                                       4. on motion: 1/n at the likely occupied voxels
//                                                          that touch the robot
//
// Where this departs from the seed (each a setting; the seed's behaviour in brackets; measured in
// docs/experiment.md): motion is measured against the anchor, the cloud of the last detected motion,
// not only the previous cloud, so that a push slower than T_max a frame adds up [previous]; the OGM
// moves rigidly with the object by the detected motion, so that the robot meets the object where it
// is now [stays where it was built]; step 4 weighs the voxels by their distance outside the robot
// (Eq. 4.5) before Eq. 4.1, so that the voxels the robot reaches carry the contact [1/n]. A still
// frame may also leave the robot's surface voxels alone (`sensor_still_surface`); the default frees
// them as the seed does, which measured better.
//
// The OGM is our own Morton grid at `ogm_voxel_m` (seed: 1 mm): sorted voxel codes with a dense
// probability array and an open-addressing index. Lifetime: the RobotModel and Scene must outlive the
// generator (held by reference). Thread-safety: one stream per object.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/scene.hpp"
#include "contactfuse/core/types.hpp"

namespace contactfuse {

/// Step 3's reference: the cloud that the current one is registered onto by ICP.
enum class MotionReference {
  kPrevious,  ///< the previous cloud (the seed: t^k against t^(k−1))
  kAnchor,  ///< the cloud of the last detected motion, the first cloud before any
};
[[nodiscard]] const char* motion_reference_name(MotionReference r);
/// "previous" or "anchor"; false (out unchanged) for anything else.
[[nodiscard]] bool parse_motion_reference(const std::string& text, MotionReference& out);

struct RangeGeneratorConfig {
  std::string source = "range";  ///< the clouds' source id, non-empty
  double ogm_voxel_m = 0.002;  ///< OGM resolution [m], > 0 (seed: 0.001)
  double surface_tolerance_m = 0.003;  ///< |distance to the robot| that counts as on its surface [m], > 0
  /// T_max [m], ≥ 0. Measured on the touch experiment (docs/experiment.md): 2 mm against the anchor
  /// (the first implementation's 5 mm missed most pushes of a few millimetres).
  double motion_translation_m = 0.002;
  double motion_rotation_rad = 0.05;  ///< Θ_max [rad], ≥ 0
  double occupied_threshold = 0.6;  ///< OGM probability that makes a hypothesis on motion, in [0, 1]
  double max_occlusion_m = 0.5;  ///< how far behind a point the occluded segment may reach [m], > 0
  /// Step along each occlusion ray when the OGM is built, in OGM voxel edges. First implementation's
  /// value, not yet tuned: half a voxel, so that a ray misses few of the voxels it crosses.
  double ogm_ray_step_voxels = 0.5;
  /// Step 1 casts one occlusion ray per OGM voxel of the first view (from its first point) instead of
  /// one per point (false: the seed). The seen voxels are the same; a dense view's cost follows its
  /// surface in voxels, not its points (measured: docs/generators.md, "Range: the first view's cost").
  bool ogm_one_ray_per_voxel = true;
  /// The OGM's bound, in voxels (about 115 bytes each, 1.9 GB at the default): a first view that
  /// would make more is a generator failure naming this, before it takes the memory. 2^24: 20× the
  /// densest views measured (0.8–1.5 M voxels, docs/generators.md), in [1, 2^32].
  std::size_t ogm_max_voxels = std::size_t{1} << 24;
  double ogm_seen_prior = 1.0;  ///< initial P(c) of a voxel holding an object point (the seed's value)
  double ogm_occluded_prior = 0.5;  ///< initial P(c) of an occluded voxel: no information (the seed's value)
  /// The virtual contact sensor, P(z|c) of Eq. 4.10, by where a voxel is relative to the robot's
  /// spheres; each enters Eq. 4.11. Outside the robot Eq. 4.10 gives 0.5, no information, which
  /// leaves a voxel unchanged: those voxels are not updated. Each is in [0, 1); 0 sets P(c|z) to 0.
  double sensor_inside = 0.0;  ///< inside the robot, when the object moved (the seed's value)
  double sensor_surface = 0.9;  ///< on the robot's surface, when the object moved (the seed's value)
  double sensor_still = 0.0;  ///< inside the robot, when it did not (the seed's value, §4.4.4)
  /// On the robot's surface, when the object did not move, in [0, 1). The seed frees these too (0);
  /// 0.5, no information, would keep the voxels where a push below T_max already touches the object,
  /// but measured worse (docs/experiment.md), so the default is the seed's.
  double sensor_still_surface = 0.0;
  /// The contact is held while the object is still (not in the seed): once motion has produced
  /// hypotheses, a still frame on which the robot is still on (or in) some of those voxels keeps them
  /// (no Eq. 4.10 update there) and delivers them again, shares renormalised; the latch is let go when
  /// the robot leaves all of them. Without it the contact is cleared as soon as the pushed object stops
  /// while the hand still presses (Range matched 8 of 31 contacts at the hold against 17 at its best
  /// frame on logs of an independent physics engine). false: the seed.
  bool hold_contact = true;
  /// A detected motion counts only when the robot moved within this long before the cloud [s] (not in
  /// the seed, whose premise it is: §4.4.4 reads the object's motion as the robot's push). Moved: a
  /// sphere centre of `links` went robot_motion_min_m or more since the previous cloud. Allow for the
  /// camera's latency: the default is a Kinect-class 0.1 s plus half a frame at 10 Hz. Without it,
  /// ICP's answer on a still scene (noise, the hand's occlusion) made Range's false contacts while the
  /// hand held still (docs/experiment.md). ≤ 0: off (the seed).
  double robot_motion_window_s = 0.15;
  double robot_motion_min_m = 0.001;  ///< ≥ 0 [m]
  /// Step 3's reference cloud (see MotionReference; the seed: kPrevious).
  MotionReference motion_reference = MotionReference::kAnchor;
  /// On detected motion, the OGM moves rigidly with the object by ICP's transform (the object is
  /// rigid), so that Eq. 4.10 meets the robot with the voxels where the object is now. false: the
  /// OGM stays where it was built (the seed).
  bool ogm_follows_object = true;
  /// Step 4's shares. 0: the seed's 1/n at every hypothesis. > 0: a hypothesis at distance d > 0
  /// outside the robot's surface weighs λ² / (λ² + d²) (Eq. 4.5, λ = this [m]; 1 at d ≤ 0), and the
  /// weights are normalised to sum 1 (Eq. 4.1), so that the voxels the robot reaches carry the contact.
  /// Measured on the touch experiment: 0.25 mm (docs/experiment.md), ≥ 0.
  double share_lambda_m = 0.00025;
  /// Each cloud is cut to its largest connected component (points joined by steps of at most this
  /// [m]) before it builds the OGM or enters ICP, so that points the segmentation left on the robot
  /// neither become OGM voxels nor drag ICP along with the hand. 0: every point (the seed), ≥ 0.
  /// A cloud whose points lie farther apart than this (the largest component keeps under half of
  /// them, the median spacing is above half the gap) is joined at 2.5 × its median spacing instead,
  /// with a warning (point_clusters.hpp: cluster_gap_for); a 2.5 cm lattice was cut to one point.
  double cloud_cluster_gap_m = 0.02;
  /// Before that, points less than this above the scene's table plane are dropped (not in the seed),
  /// ≥ 0 [m]. A producer's table band is often narrower than the camera's noise: a Kinect-class camera
  /// 1.7 m away has 4 mm axial noise and 8 mm disparity steps, and the touch experiment's 1 cm band
  /// left 70 % of a cloud on the table. Those points hold ICP to the still table and, where a finger
  /// passes low, make contacts on it. Range then sees no contact in an object's lowest 2 cm (Force
  /// does). Only with a table in the scene; 0: every point (the seed).
  double table_clearance_m = 0.02;
  /// Object motion by PCL's ICP (step 3). The first implementation's values, not yet tuned.
  int icp_max_iterations = 30;  ///< iterations at most
  double icp_max_correspondence_m = 0.05;  ///< point pairs farther apart than this are ignored [m]
  /// ICP also stops once a step moves less than √this [m] (PCL's transformation epsilon, in m²) and
  /// rotates by θ with cos θ ≥ 1 − this, unless icp_rotation_epsilon is set. 0: PCL's default (only
  /// a step of exactly zero stops it).
  double icp_transformation_epsilon_m2 = 1e-10;  ///< 10 µm steps: 1/200 of an OGM voxel (measured: docs/experiment.md)
  /// When > 0, cos θ of a step's rotation at or above which it counts as still (PCL's transformation
  /// rotation epsilon). 0: PCL's default, 1 − icp_transformation_epsilon_m2.
  double icp_rotation_epsilon = 0.0;
  /// ICP also stops once the mean squared pair distance changes by less than this fraction from one
  /// step to the next (PCL's Euclidean fitness epsilon). 0: never (as PCL's default, −DBL_MAX).
  double icp_fitness_epsilon = 0.0;
  std::vector<std::string> links;  ///< robot links of the virtual sensor; empty = all

  /// Throws InputError naming the first bad field (links are checked against the robot by the
  /// generator's constructor, which calls this).
  void validate() const;
  friend bool operator==(const RangeGeneratorConfig&, const RangeGeneratorConfig&) = default;
};

class RangeGenerator {
 public:
  /// Throws InputError for a bad config (RangeGeneratorConfig::validate), ModelError for an unknown link.
  RangeGenerator(const RobotModel& robot, const Scene& scene, const RangeGeneratorConfig& config = {});
  ~RangeGenerator();

  /// Step 1; `object` in the root frame. Throws InputError for an empty cloud or non-finite points.
  /// A cloud of which no point is left (all on the table) builds nothing: ogm_voxels() stays 0, with a
  /// warning, and the next view may initialize again.
  void initialize(const Eigen::Vector3d& camera_origin_m, const PointCloudSoA& object);
  /// Steps 2–4, `object` in the root frame; an empty cloud unless the object moved.
  [[nodiscard]] HypothesisCloud generate(const LinkPoses& poses, const PointCloudSoA& object, double t_s);

  [[nodiscard]] std::size_t ogm_voxels() const;
  /// OGM probability of the voxel holding p, or −1 when the OGM has no such voxel.
  [[nodiscard]] double ogm_probability(const Eigen::Vector3d& p_m) const;
  [[nodiscard]] bool last_motion() const;  ///< whether the last generate() saw the object move
  /// What made the last initialize() or generate() use less of its cloud than given, in words (the
  /// cluster gap widened to the cloud's point spacing; a cloud too sparse for ICP): empty when nothing.
  [[nodiscard]] const std::vector<std::string>& last_warnings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace contactfuse
