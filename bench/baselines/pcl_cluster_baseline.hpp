// Baseline: PCL's EuclideanClusterExtraction (pcl::search::KdTree<PointXYZ>),
// for comparison with contactfuse's clustering. PCL stays inside the .cpp.
#pragma once

#include <cstddef>
#include <vector>

namespace contactfuse::bench {

// Returns the number of clusters. labels[i] is the cluster index of point i,
// in the order PCL returns clusters (largest first), or -1 if i is in none.
// That never happens here, because min cluster size is 1 and max is n.
//
// PCL works in float: points become PointXYZ, and the tolerance is cast to
// float and compared strictly against squared float distances. So a tolerance
// that is only barely above a neighbour distance can miss that neighbour.
// The points are re-centred on their mean before the float cast to keep that
// error small. For grid pitch v, any tolerance in (sqrt(3) v, 2 v) gives
// 26-adjacency; the midpoint ~1.866 v is the float-robust choice. sqrt(3) v
// (1 + 1e-6) is not: it split a connected 200-voxel diagonal chain into
// 33-83 clusters even after re-centring.
std::size_t pcl_euclidean_clusters(const std::vector<double>& x, const std::vector<double>& y,
                                   const std::vector<double>& z, double tolerance_m, std::vector<int>& labels);

}  // namespace contactfuse::bench
