// Points on the surface of the union of a robot's link spheres, about `spacing_m` apart: the surface
// the motion, finger-pose and simulator generators cover with hypotheses.
//
//   SurfaceSampler sampler(robot, links, spacing_m);      links: indices, empty = every link
//   sampler.sample(poses, selected, x, y, z);             selected: a subset of links, empty = all
//
// The surface kernels::sample_sphere_surfaces samples over the selected links' spheres (the reference
// it is tested against), computed faster: each link's lattice, minus the points its own spheres
// cover, is built once in the link frame; a frame only moves them and tests them against the spheres
// of other selected links whose bounding spheres overlap. The lattice turns with its link (the
// reference's is fixed to the root axes), so a still link gives the same points frame after frame.
// Thread-safety: immutable after construction; sample() may run concurrently.
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "contactfuse/model/robot_model.hpp"

namespace contactfuse {

class SurfaceSampler {
 public:
  /// Throws InputError when spacing_m would put more than 1e7 samples on one sphere.
  SurfaceSampler(const RobotModel& robot, std::vector<int> links, double spacing_m);

  /// Appends the samples of the union of `selected` (indices among links(); empty = all of them; a
  /// link listed twice counts once).
  void sample(const LinkPoses& poses, const std::vector<int>& selected, std::vector<double>& x, std::vector<double>& y,
              std::vector<double>& z) const;

  const std::vector<int>& links() const { return links_; }

 private:
  struct Link {
    std::vector<Eigen::Vector3d> points;  // lattice points on the surface of this link's own union
    std::vector<LinkSphere> spheres;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // a sphere enclosing every sphere of the link
    double radius = -1.0;  // < 0: the link has no spheres
  };
  std::vector<int> links_;
  std::vector<Link> cache_;  // parallel to links_
};

}  // namespace contactfuse
