#include "baselines/pcl_cluster_baseline.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <cstdint>

namespace contactfuse::bench {

std::size_t pcl_euclidean_clusters(const std::vector<double>& x, const std::vector<double>& y,
                                   const std::vector<double>& z, double tolerance_m, std::vector<int>& labels) {
  const std::size_t n = x.size();
  labels.assign(n, -1);
  // PCL's extract() returns nothing for an empty cloud anyway. Returning here
  // skips building a cloud and a tree for nothing.
  if (n == 0) return 0;

  // The mean is taken in double so the float coordinates stay small relative
  // to the tolerance (see header).
  double mx = 0.0, my = 0.0, mz = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
    mz += z[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  mz /= static_cast<double>(n);

  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->points.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    cloud->points[i] =
        pcl::PointXYZ(static_cast<float>(x[i] - mx), static_cast<float>(y[i] - my), static_cast<float>(z[i] - mz));
  cloud->width = static_cast<std::uint32_t>(n);
  cloud->height = 1;  // unorganised: extract() would otherwise pick OrganizedNeighbor
  cloud->is_dense = true;

  // sorted=false, the same as extract()'s own fallback tree. Clustering only
  // needs radius membership, so sorting the neighbours would just cost time.
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>(false));

  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance_m);
  ec.setMinClusterSize(1);
  ec.setMaxClusterSize(static_cast<pcl::uindex_t>(n));
  ec.setSearchMethod(tree);  // extract() builds the tree on the input itself
  ec.setInputCloud(cloud);

  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);

  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto idx : clusters[c].indices) labels[static_cast<std::size_t>(idx)] = static_cast<int>(c);
  return clusters.size();
}

}  // namespace contactfuse::bench
