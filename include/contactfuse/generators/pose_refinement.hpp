// contactfuse — refining a perceived object pose on the camera's cloud of the object.
//
//   ObjectPoseRefinement r = refine_object_pose(object_scene, cloud_root, perceived, config);
//   if (r.accepted) use r.pose;           else keep what you had (r.reason says why)
//
// The simulator generator (§4.5.2) predicts contacts where the robot meets the object at its
// perceived pose; the seed's experiment perturbs that pose by N(0, 2 cm) per axis, and a prediction
// 3.5 cm off lifts the wrong hypotheses. A perception stack ends such an estimate with a model-to-
// cloud registration; this is that step: ICP of the cloud onto the mesh surface itself (Embree
// closest-point queries, so every cloud point is matched to the exact nearest surface point, not to
// a sample), each step a Gauss–Newton point-to-plane fit. The matching radius starts at
// `start_correspondence_m` and shrinks to three times the residual, down to
// `final_correspondence_m`, so points of the hand or the table that segmentation left fall out.
// The answer is accepted only when enough of the cloud lies on the surface at the end.
// Thread-safety: a pure function of its inputs (the scene's queries are const).
#pragma once

#include <cstddef>
#include <string>

#include <Eigen/Geometry>

#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/model/scene.hpp"

namespace contactfuse {

struct ObjectPoseRefinementConfig {
  bool enabled = true;  ///< false: the perceived pose is used as given (the seed)
  double start_correspondence_m = 0.06;  ///< first matching radius [m], > 0: covers 2 cm per axis (3.5 cm) with room
  double final_correspondence_m = 0.006;  ///< smallest matching radius [m], in (0, start]
  int max_iterations = 40;  ///< ≥ 1
  /// Stop when a step moves every matched point less than this [m] and the radius no longer shrinks; > 0.
  double converged_step_m = 1e-5;
  std::size_t min_points = 30;  ///< fewer matched points at the end: not accepted, ≥ 3
  double min_inlier_fraction = 0.5;  ///< of the cloud, within the final radius at the end, in (0, 1]
  /// Residual of the matched points at the end [m], > 0. They lie within final_correspondence_m, so
  /// at the defaults (6 mm: at most 3.5 mm for noise spread evenly in the band) the inlier fraction
  /// is what refuses a poor fit; this bound matters when it is set below final / √3.
  double max_rms_m = 0.004;
  std::size_t max_points = 600;  ///< the cloud is thinned to about this many (every k-th point), ≥ 3

  /// Throws InputError naming the first bad field.
  void validate() const;
  friend bool operator==(const ObjectPoseRefinementConfig&, const ObjectPoseRefinementConfig&) = default;
};

struct ObjectPoseRefinement {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< object frame → root; the refined pose if accepted
  bool accepted = false;
  double rms_m = 0.0;  ///< residual of the matched points at the end [m]
  std::size_t inliers = 0;  ///< cloud points (of those used) within the final radius at the end
  std::size_t used = 0;  ///< cloud points used (after thinning)
  int iterations = 0;
  std::string reason;  ///< why not accepted; empty when accepted
};

/// `object` holds the object's mesh at the identity (its own frame); `cloud_root` its points in the
/// root frame; `initial` the pose to start from. Non-finite points are skipped. Throws InputError for
/// a bad config.
[[nodiscard]] ObjectPoseRefinement refine_object_pose(const Scene& object, const PointCloudSoA& cloud_root,
                                                      const Eigen::Isometry3d& initial,
                                                      const ObjectPoseRefinementConfig& config = {});

}  // namespace contactfuse
