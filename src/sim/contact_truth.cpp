#include "contactfuse/sim/contact_truth.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace contactfuse {
namespace {

/// Gap (distance to the surface minus radius) of every sphere moved by `offset`, and its closest points.
void gaps(const SphereCloud& s, const Scene& object, const Eigen::Vector3d& offset, double reach_m, ClosestPoints& hits,
          std::vector<double>& gap) {
  std::vector<double> x(s.size()), y(s.size()), z(s.size());
  for (std::size_t j = 0; j < s.size(); ++j)
    x[j] = s.cx[j] + offset.x(), y[j] = s.cy[j] + offset.y(), z[j] = s.cz[j] + offset.z();
  object.closest_points(x, y, z, reach_m, hits);
  gap.resize(s.size());
  for (std::size_t j = 0; j < s.size(); ++j) gap[j] = hits.distance[j] - s.r[j];  // +∞ when nothing is in reach
}

}  // namespace

double travel_to_contact(const SphereCloud& spheres, const Scene& object, const Eigen::Vector3d& direction,
                         double max_travel_m, double tolerance_m) {
  const double length = direction.norm();
  if (!(length > 0.0) || !std::isfinite(length))
    throw InputError("travel_to_contact: the direction must be finite and not zero");
  if (spheres.size() == 0) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d d = direction / length;
  const double r_max = *std::max_element(spheres.r.begin(), spheres.r.end());
  ClosestPoints hits;
  std::vector<double> gap;
  for (double s = 0.0; s <= max_travel_m;) {
    gaps(spheres, object, s * d, r_max + (max_travel_m - s) + tolerance_m, hits, gap);
    const double g = *std::min_element(gap.begin(), gap.end());
    if (g <= tolerance_m) return s;
    if (!std::isfinite(g)) break;  // nothing within reach of the rest of the travel
    s += g;
  }
  return std::numeric_limits<double>::infinity();
}

std::vector<TrueContact> true_contacts(const SphereCloud& spheres, const Scene& object, const TruthConfig& config) {
  ClosestPoints hits;
  std::vector<double> gap;
  const double r_max = spheres.size() ? *std::max_element(spheres.r.begin(), spheres.r.end()) : 0.0;
  gaps(spheres, object, Eigen::Vector3d::Zero(), r_max + config.touch_tolerance_m, hits, gap);
  std::vector<std::size_t> touching;
  for (std::size_t j = 0; j < spheres.size(); ++j)
    if (gap[j] <= config.touch_tolerance_m) touching.push_back(j);
  // Single linkage over the touching spheres' surface points (a handful: quadratic is fine).
  std::vector<std::size_t> root(touching.size());
  std::iota(root.begin(), root.end(), std::size_t{0});
  const auto find = [&](std::size_t i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  const auto point = [&](std::size_t j) { return Eigen::Vector3d(hits.x[j], hits.y[j], hits.z[j]); };
  for (std::size_t a = 0; a < touching.size(); ++a)
    for (std::size_t b = a + 1; b < touching.size(); ++b)
      if ((point(touching[a]) - point(touching[b])).norm() <= config.patch_radius_m) root[find(b)] = find(a);
  std::vector<TrueContact> out;
  std::vector<std::size_t> patch_of(touching.size());
  std::vector<double> weight;
  for (std::size_t a = 0; a < touching.size(); ++a) {
    const std::size_t r = find(a);
    if (r == a)
      patch_of[a] = out.size(), out.emplace_back(), weight.push_back(0.0);
    else
      patch_of[a] = patch_of[r];
  }
  std::vector<Eigen::Vector3d> plain(out.size(), Eigen::Vector3d::Zero());
  for (std::size_t a = 0; a < touching.size(); ++a) {
    const std::size_t j = touching[a];
    TrueContact& c = out[patch_of[a]];
    const double depth = std::max(0.0, -gap[j]);
    const Eigen::Vector3d p = point(j), centre(spheres.cx[j], spheres.cy[j], spheres.cz[j]);
    c.position_m += depth * p;
    plain[patch_of[a]] += p;
    weight[patch_of[a]] += depth;
    c.normal += (centre - p).normalized();
    if (c.spheres == 0 || depth > c.depth_m) c.depth_m = depth, c.link = spheres.link[j];
    ++c.spheres;
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    TrueContact& c = out[k];
    // All grazing (depth 0): the plain mean of the surface points.
    c.position_m = weight[k] > 0.0 ? Eigen::Vector3d(c.position_m / weight[k])
                                   : Eigen::Vector3d(plain[k] / static_cast<double>(c.spheres));
    c.normal.normalize();
  }
  return out;
}

}  // namespace contactfuse
