#include "generators/surface_sampler.hpp"

#include <algorithm>

#include "contactfuse/core/types.hpp"
#include "geometry/spheres.hpp"

namespace contactfuse {

SurfaceSampler::SurfaceSampler(const RobotModel& robot, std::vector<int> links, double spacing_m)
    : links_(std::move(links)) {
  if (links_.empty())
    for (std::size_t i = 0; i < robot.links().size(); ++i) links_.push_back(static_cast<int>(i));
  cache_.resize(links_.size());
  std::vector<double> x, y, z;
  for (std::size_t l = 0; l < links_.size(); ++l) {
    Link& link = cache_[l];
    link.spheres = robot.spheres(links_[l]);
    if (link.spheres.empty()) continue;
    for (const LinkSphere& s : link.spheres) link.centre += s.center_m;
    link.centre /= static_cast<double>(link.spheres.size());
    link.radius = 0.0;
    for (const LinkSphere& s : link.spheres)
      link.radius = std::max(link.radius, (s.center_m - link.centre).norm() + s.radius_m);
    // The reference's test within one link, once: a lattice point strictly inside a sibling sphere.
    for (std::size_t j = 0; j < link.spheres.size(); ++j) {
      const LinkSphere& s = link.spheres[j];
      if (4.0 * 3.14159265358979 * s.radius_m * s.radius_m / (spacing_m * spacing_m) > 1e7)
        throw InputError("surface spacing " + std::to_string(spacing_m) +
                         " m would put more than 1e7 samples on a sphere of radius " + std::to_string(s.radius_m) +
                         " m");
      x.clear(), y.clear(), z.clear();
      kernels::sphere_lattice(s.center_m.x(), s.center_m.y(), s.center_m.z(), s.radius_m, spacing_m, x, y, z);
      for (std::size_t k = 0; k < x.size(); ++k) {
        const Eigen::Vector3d p(x[k], y[k], z[k]);
        bool covered = false;
        for (std::size_t o = 0; o < link.spheres.size() && !covered; ++o)
          covered = o != j &&
                    (p - link.spheres[o].center_m).squaredNorm() < link.spheres[o].radius_m * link.spheres[o].radius_m;
        if (!covered) link.points.push_back(p);
      }
    }
  }
}

void SurfaceSampler::sample(const LinkPoses& poses, const std::vector<int>& selected, std::vector<double>& x,
                            std::vector<double>& y, std::vector<double>& z) const {
  std::vector<std::size_t> chosen;  // positions in links_
  if (selected.empty()) {
    for (std::size_t l = 0; l < links_.size(); ++l) chosen.push_back(l);
  } else {
    for (const int link : selected)
      if (const auto it = std::find(links_.begin(), links_.end(), link); it != links_.end())
        if (const auto at = static_cast<std::size_t>(it - links_.begin());
            std::find(chosen.begin(), chosen.end(), at) == chosen.end())
          chosen.push_back(at);  // a link listed twice is sampled once
  }
  // Bounding spheres and sphere centres of the chosen links in the root frame.
  std::vector<Eigen::Vector3d> centre(chosen.size());
  std::vector<std::vector<Eigen::Vector3d>> sphere_centres(chosen.size());
  for (std::size_t c = 0; c < chosen.size(); ++c) {
    const Link& link = cache_[chosen[c]];
    const Eigen::Isometry3d& pose = poses.at(static_cast<std::size_t>(links_[chosen[c]]));
    centre[c] = pose * link.centre;
    for (const LinkSphere& s : link.spheres) sphere_centres[c].push_back(pose * s.center_m);
  }
  std::vector<std::size_t> neighbours;
  for (std::size_t c = 0; c < chosen.size(); ++c) {
    const Link& link = cache_[chosen[c]];
    if (link.radius < 0) continue;
    neighbours.clear();
    for (std::size_t o = 0; o < chosen.size(); ++o)
      if (o != c && cache_[chosen[o]].radius >= 0 &&
          (centre[o] - centre[c]).norm() < link.radius + cache_[chosen[o]].radius)
        neighbours.push_back(o);
    const Eigen::Isometry3d& pose = poses.at(static_cast<std::size_t>(links_[chosen[c]]));
    for (const Eigen::Vector3d& local : link.points) {
      const Eigen::Vector3d p = pose * local;
      bool covered = false;
      for (std::size_t n = 0; n < neighbours.size() && !covered; ++n) {
        const Link& other = cache_[chosen[neighbours[n]]];
        const std::vector<Eigen::Vector3d>& centres = sphere_centres[neighbours[n]];
        for (std::size_t s = 0; s < centres.size() && !covered; ++s)
          covered = (p - centres[s]).squaredNorm() < other.spheres[s].radius_m * other.spheres[s].radius_m;
      }
      if (!covered) x.push_back(p.x()), y.push_back(p.y()), z.push_back(p.z());
    }
  }
}

}  // namespace contactfuse
