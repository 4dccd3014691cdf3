#include "generators/serial_kdtree.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <flann/util/result_set.h>

namespace contactfuse {

namespace {

/// PCL's DefaultPointRepresentation<PointXYZ>: x, y, z; a point is valid when all three are finite.
bool valid(const pcl::PointXYZ& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

/// PCL's SearchParams for k searches: every leaf checked (exact), no error bound, nearest first.
const flann::SearchParams kExact(-1, 0.0f, true);

}  // namespace

void SerialKdTree::setInputCloud(const PointCloudConstPtr& cloud, const IndicesConstPtr& indices) {
  // What pcl::search::KdTree keeps, without building its own FLANN index (only ours is searched).
  input_ = cloud;
  indices_ = indices;
  points_.clear();
  mapping_.clear();
  index_.reset();
  if (!cloud) return;
  const auto add = [&](pcl::index_t i) {
    const pcl::PointXYZ& p = (*cloud)[static_cast<std::size_t>(i)];
    if (!valid(p)) return;
    mapping_.push_back(i);
    points_.insert(points_.end(), {p.x, p.y, p.z});
  };
  if (indices) {
    for (const pcl::index_t i : *indices) add(i);
  } else {
    for (std::size_t i = 0; i < cloud->size(); ++i) add(static_cast<pcl::index_t>(i));
  }
  if (mapping_.empty()) return;  // PCL builds nothing either, and finds nothing
  index_ = std::make_unique<flann::KDTreeSingleIndex<flann::L2_Simple<float>>>(
      flann::Matrix<float>(points_.data(), mapping_.size(), 3), flann::KDTreeSingleIndexParams(15));
  index_->buildIndex();
}

int SerialKdTree::nearestKSearch(const pcl::PointXYZ& point, int k, pcl::Indices& k_indices,
                                 std::vector<float>& k_sqr_distances) const {
  // As pcl::KdTreeFLANN::nearestKSearch and FLANN's knnSearch answer one query, step for step.
  const std::size_t want = std::min<std::size_t>(static_cast<unsigned int>(k), mapping_.size());
  k_indices.resize(want);
  k_sqr_distances.resize(want);
  if (want == 0 || !index_) return 0;
  const float query[3] = {point.x, point.y, point.z};
  std::vector<std::size_t> rows(want);
  std::size_t found = 0;
  if (want > KNN_HEAP_THRESHOLD) {
    flann::KNNResultSet2<float> result(want);
    index_->findNeighbors(result, query, kExact);
    found = std::min(result.size(), want);
    result.copy(rows.data(), k_sqr_distances.data(), found, kExact.sorted);
  } else {
    flann::KNNSimpleResultSet<float> result(want);
    index_->findNeighbors(result, query, kExact);
    found = std::min(result.size(), want);
    result.copy(rows.data(), k_sqr_distances.data(), found, kExact.sorted);
  }
  // PCL maps every one of the k rows, found or not (rows not found are row 0, as in its zeroed buffer).
  for (std::size_t i = 0; i < want; ++i) k_indices[i] = mapping_[rows[i]];
  return static_cast<int>(want);
}

int SerialKdTree::radiusSearch(const pcl::PointXYZ&, double, pcl::Indices&, std::vector<float>&, unsigned int) const {
  throw std::logic_error("SerialKdTree serves nearestKSearch only (the range generator's ICP)");
}

}  // namespace contactfuse
