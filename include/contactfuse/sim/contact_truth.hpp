// contactfuse — exact ground truth for simulated touches: where the robot's geometry (its sphere model,
// the same one every generator uses) meets an object mesh.
//
//   travel_to_contact(spheres, object, d, max)   how far the spheres can move along d before first touch
//   true_contacts(spheres, object)               the contact patches of a pose, one point each
//
// First contact is found by sphere tracing: g(s) = min_j (|c_j + s·d − mesh| − r_j) is 1-Lipschitz in
// s for a rigid translation, so stepping s by g(s) never passes the first touch. A patch is a group of
// touching spheres whose closest surface points lie within patch_radius_m of each other (single
// linkage); its point is the penetration-weighted mean of those surface points, as a centre of
// pressure would be for a stiffness proportional to depth.
// Distances are to the mesh surface (Scene::closest_points, exact): sphere centres must stay outside the
// object, which holds while pushes are shallower than the smallest sphere radius.
// Thread-safety: pure functions; the scene's queries are const.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/scene.hpp"

namespace contactfuse {

struct TruthConfig {
  double touch_tolerance_m = 1e-6;  ///< a sphere touches when its gap to the surface is at most this
  double patch_radius_m = 0.015;  ///< touching spheres whose surface points are this close form one patch
  friend bool operator==(const TruthConfig&, const TruthConfig&) = default;
};

struct TrueContact {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< on the object surface
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< unit, from the object into the robot
  double depth_m = 0.0;  ///< deepest penetration of the patch's spheres
  int link = -1;  ///< the deepest sphere's link
  std::size_t spheres = 0;
};

/// Distance [m] the spheres can translate along `direction` (any length, not zero) before one touches
/// the object, or +∞ when none does within max_travel_m. 0 when one already touches.
[[nodiscard]] double travel_to_contact(const SphereCloud& spheres, const Scene& object,
                                       const Eigen::Vector3d& direction, double max_travel_m,
                                       double tolerance_m = 1e-7);

/// The patches where the spheres touch the object, in the order of their first sphere.
[[nodiscard]] std::vector<TrueContact> true_contacts(const SphereCloud& spheres, const Scene& object,
                                                     const TruthConfig& config = {});

}  // namespace contactfuse
