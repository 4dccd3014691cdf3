// The k-d tree the range generator's ICP searches: PCL's answers, without an OpenMP region a query.
//
//   auto tree = std::make_shared<SerialKdTree>();
//   icp.setSearchMethodTarget(tree);   // before align(); the tree is built on the target there
//
// pcl::search::KdTree answers a query through FLANN's knnSearch, which opens `#pragma omp parallel`
// (of one thread) around it. ICP asks once per point and iteration, and libgomp's team start and
// futex per region were over half of the range generator's time on the touch experiment's logs
// (perf: libgomp and futex syscalls; docs/benchmarks.md, "Reading the numbers"). This tree builds the
// index PCL builds (FLANN's single k-d tree, 15 points a leaf, over the cloud's valid points, in the
// same order) and walks it with FLANN's own search, so that every answer, ties included, is PCL's
// (tests/generators/test_serial_kdtree.cpp). Only the searches ICP makes are served: nearestKSearch;
// radiusSearch is refused with an exception. A private header of the generators: it includes PCL.
#pragma once

#include <memory>
#include <vector>

#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

namespace contactfuse {

class SerialKdTree : public pcl::search::KdTree<pcl::PointXYZ> {
 public:
  using Base = pcl::search::KdTree<pcl::PointXYZ>;
  using Ptr = std::shared_ptr<SerialKdTree>;
  using Base::nearestKSearch;  // the overloads by index, which call the one below

  SerialKdTree() : Base(/*sorted=*/true) {}

  /// Builds the index over the valid (finite) points of `cloud`, or of its `indices`.
  void setInputCloud(const PointCloudConstPtr& cloud, const IndicesConstPtr& indices = IndicesConstPtr()) override;
  /// The k nearest valid points, nearest first: the indices and squared distances PCL's tree gives.
  int nearestKSearch(const pcl::PointXYZ& point, int k, pcl::Indices& k_indices,
                     std::vector<float>& k_sqr_distances) const override;
  /// Not served (ICP does not ask): throws std::logic_error.
  int radiusSearch(const pcl::PointXYZ& point, double radius, pcl::Indices& k_indices,
                   std::vector<float>& k_sqr_distances, unsigned int max_nn = 0) const override;

 private:
  std::vector<float> points_;  // the valid points, x y z each, in cloud (or indices) order
  std::vector<pcl::index_t> mapping_;  // row of points_ -> index in the cloud
  std::unique_ptr<flann::KDTreeSingleIndex<flann::L2_Simple<float>>> index_;
};

}  // namespace contactfuse
