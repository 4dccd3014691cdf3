// SerialKdTree against PCL's pcl::search::KdTree: the same neighbours, in the same order, with the same
// squared distances bit for bit, ties included (quantised coordinates make equidistant points common,
// as a depth camera's do), over invalid points and index subsets; the range generator's ICP relies on
// it to give PCL's registrations without an OpenMP region a query.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include <pcl/point_cloud.h>

#include "generators/serial_kdtree.hpp"

namespace contactfuse {
namespace {

/// n points on a 1 mm lattice in a 1.5 cm cube (many equidistant neighbours), a NaN point every 17th.
pcl::PointCloud<pcl::PointXYZ>::Ptr lattice_cloud(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> cell(0, 15);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (std::size_t i = 0; i < n; ++i) {
    pcl::PointXYZ p(0.001f * static_cast<float>(cell(rng)), 0.001f * static_cast<float>(cell(rng)),
                    0.001f * static_cast<float>(cell(rng)));
    if (i % 17 == 5) p.y = std::numeric_limits<float>::quiet_NaN();
    cloud->push_back(p);
  }
  return cloud;
}

void expect_same_answers(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, const pcl::IndicesConstPtr& indices,
                         std::uint32_t seed) {
  pcl::search::KdTree<pcl::PointXYZ> pcl_tree;
  SerialKdTree ours;
  pcl_tree.setInputCloud(cloud, indices);
  ours.setInputCloud(cloud, indices);
  EXPECT_EQ(ours.getInputCloud(), cloud);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> cell(-2, 17);
  std::size_t ties = 0;
  for (int q = 0; q < 400; ++q) {
    // Half the queries on the lattice (exact ties), half between its points.
    const float jitter = q % 2 ? 0.0005f : 0.0f;
    const pcl::PointXYZ query(0.001f * static_cast<float>(cell(rng)) + jitter, 0.001f * static_cast<float>(cell(rng)),
                              0.001f * static_cast<float>(cell(rng)) - jitter);
    for (const int k : {1, 5, 300}) {  // 300: past FLANN's heap threshold (250), its other result set
      pcl::Indices want_i, got_i;
      std::vector<float> want_d, got_d;
      const int want = pcl_tree.nearestKSearch(query, k, want_i, want_d);
      const int got = ours.nearestKSearch(query, k, got_i, got_d);
      ASSERT_EQ(got, want) << "query " << q << ", k " << k;
      ASSERT_EQ(got_i, want_i) << "query " << q << ", k " << k;
      ASSERT_EQ(got_d.size(), want_d.size());
      for (std::size_t i = 0; i < got_d.size(); ++i)
        ASSERT_EQ(std::bit_cast<std::uint32_t>(got_d[i]), std::bit_cast<std::uint32_t>(want_d[i]));
      if (k == 5 && want_d.size() > 1 && want_d[0] == want_d[1]) ++ties;
    }
  }
  EXPECT_GT(ties, 40u) << "the queries should meet equidistant neighbours, where tree order decides";
}

TEST(SerialKdTree, AnswersAsPclsTreeDoesTiesAndInvalidPointsIncluded) {
  expect_same_answers(lattice_cloud(3000, 1), nullptr, 2);
}

TEST(SerialKdTree, AnswersAsPclsTreeDoesOnAnIndexSubset) {
  const auto cloud = lattice_cloud(3000, 3);
  auto indices = std::make_shared<pcl::Indices>();
  for (int i = 2999; i >= 0; i -= 3) indices->push_back(i);  // every third, backwards
  expect_same_answers(cloud, indices, 4);
}

TEST(SerialKdTree, AnEmptyOrAllInvalidCloudFindsNothing) {
  SerialKdTree tree;
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->push_back(pcl::PointXYZ(std::numeric_limits<float>::infinity(), 0.f, 0.f));
  tree.setInputCloud(cloud);
  pcl::Indices found{7};
  std::vector<float> distances{1.f};
  EXPECT_EQ(tree.nearestKSearch(pcl::PointXYZ(0.f, 0.f, 0.f), 1, found, distances), 0);
  EXPECT_TRUE(found.empty());
  EXPECT_THROW((void)tree.radiusSearch(pcl::PointXYZ(0.f, 0.f, 0.f), 0.1, found, distances), std::logic_error);
}

}  // namespace
}  // namespace contactfuse
