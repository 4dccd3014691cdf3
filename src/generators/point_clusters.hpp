// The largest connected component of a point cloud: the range generator keeps the object and drops
// what the segmentation left on the robot (seed §4.4.4, step 1: the object's points).
//
//   PointCloudSoA object = largest_cluster(cloud, gap_m);   points joined by chains of steps ≤ gap_m
//
// Points are binned into cubes of gap/2 (any two points in one cube are within gap, so a cube is
// connected), cubes are joined by union-find when any pair of their points lies within gap (cubes at
// most two apart per axis; the first such pair settles it), and the component with the most points
// wins, ties to the one holding the lowest point index. Exact for any extent: cubes are told apart by
// their full indices (only the hash key wraps), up to 2^62 cubes from the cloud's corner. Cost: about linear in the points for dense
// clouds (a 227k-point view: 4.5 s with a search per point, see docs/benchmarks.md), at worst the
// product of two neighbouring cubes' point counts when they lie just beyond the gap.
// Pure function; thread-safe.
#pragma once

#include "contactfuse/generators/sensor_frame.hpp"  // PointCloudSoA

namespace contactfuse {

/// Median distance from a point to its nearest other point, over an evenly strided sample of at most
/// `samples` points, each searched against the whole cloud (exact; cost samples × points). +∞ for
/// fewer than 2 points.
[[nodiscard]] double median_point_spacing(const PointCloudSoA& cloud, std::size_t samples = 64);

/// The gap that joins a cloud whose points lie farther apart than `gap_m`: when the largest component
/// at gap_m keeps under half the points and the median spacing is above gap_m / 2, the gap follows the
/// spacing (2.5 × the median spacing: a surface sampled on a grid of pitch s has its nearest
/// neighbours at s and its diagonal ones at 1.41 s). Otherwise gap_m. `largest` receives the largest
/// component at the returned gap.
struct ClusterGap {
  double gap_m = 0.0;
  double spacing_m = 0.0;  ///< the median spacing when it was measured, else 0
  bool widened = false;
};
[[nodiscard]] ClusterGap cluster_gap_for(const PointCloudSoA& cloud, double gap_m, PointCloudSoA& largest);

/// The points of the largest component, in input order. gap_m <= 0 or fewer than 2 points: the cloud
/// as it is. Precondition: finite coordinates.
PointCloudSoA largest_cluster(const PointCloudSoA& cloud, double gap_m);

}  // namespace contactfuse
