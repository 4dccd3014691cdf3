// largest_cluster (src/generators/point_clusters) against a brute-force breadth-first search over all
// pairs, on clouds made to be hard: blobs whose gaps lie just below and just above the join distance,
// points exactly at the gap, dense patches, equal-sized components (the tie rule) and far outliers.
#include <queue>
#include <random>

#include <gtest/gtest.h>

#include "generators/point_clusters.hpp"

namespace contactfuse {
namespace {

PointCloudSoA brute_force_largest(const PointCloudSoA& c, double gap) {
  const std::size_t n = c.size();
  std::vector<std::size_t> label(n, n);
  std::size_t best = n, best_size = 0;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (label[seed] != n) continue;
    std::queue<std::size_t> frontier;
    frontier.push(seed), label[seed] = seed;
    std::size_t size = 0;
    while (!frontier.empty()) {
      const std::size_t a = frontier.front();
      frontier.pop(), ++size;
      for (std::size_t b = 0; b < n; ++b) {
        const double ex = c.x[a] - c.x[b], ey = c.y[a] - c.y[b], ez = c.z[a] - c.z[b];
        if (label[b] == n && ex * ex + ey * ey + ez * ez <= gap * gap) label[b] = seed, frontier.push(b);
      }
    }
    if (size > best_size) best = seed, best_size = size;
  }
  PointCloudSoA out;
  for (std::size_t i = 0; i < n; ++i)
    if (label[i] == best) out.x.push_back(c.x[i]), out.y.push_back(c.y[i]), out.z.push_back(c.z[i]);
  return out;
}

void push(PointCloudSoA& c, double x, double y, double z) { c.x.push_back(x), c.y.push_back(y), c.z.push_back(z); }

TEST(LargestCluster, MatchesAllPairsSearchOnHardClouds) {
  const double gap = 0.02;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    PointCloudSoA c;
    const int blobs = 2 + static_cast<int>(seed % 5);
    for (int b = 0; b < blobs; ++b) {
      // Blob centres spaced so that some pairs of blobs join and some just miss.
      const double cx = b * (0.02 + 0.03 * u(rng)), spread = 0.002 + 0.02 * u(rng);
      const int points = 5 + static_cast<int>(u(rng) * (seed % 3 == 0 ? 400 : 60));
      for (int i = 0; i < points; ++i) push(c, cx + spread * u(rng), spread * u(rng), -0.5 + spread * u(rng));
    }
    push(c, 5.0, 5.0, 5.0);  // an outlier far away
    push(c, -1.0, 0.0, 0.0), push(c, -1.0 + gap, 0.0, 0.0);  // exactly the gap apart: joined
    const PointCloudSoA fast = largest_cluster(c, gap), slow = brute_force_largest(c, gap);
    EXPECT_EQ(fast.x, slow.x) << "seed " << seed;
    EXPECT_EQ(fast.y, slow.y) << "seed " << seed;
    EXPECT_EQ(fast.z, slow.z) << "seed " << seed;
    EXPECT_LT(fast.size(), c.size()) << "seed " << seed << ": the outlier always falls away";
  }
}

TEST(LargestCluster, TiesGoToTheComponentWithTheLowestPointAndGapZeroKeepsAll) {
  PointCloudSoA c;
  push(c, 1.0, 0, 0), push(c, 1.01, 0, 0);  // component A: points 0, 1
  push(c, 0.0, 0, 0), push(c, 0.01, 0, 0);  // component B: points 2, 3, same size
  const PointCloudSoA kept = largest_cluster(c, 0.02);
  EXPECT_EQ(kept.x, (std::vector<double>{1.0, 1.01}));
  EXPECT_EQ(largest_cluster(c, 0.0).size(), 4u);
  push(c, 0.02, 0, 0);  // B grows: it wins
  EXPECT_EQ(largest_cluster(c, 0.02).x, (std::vector<double>{0.0, 0.01, 0.02}));
}

TEST(LargestCluster, ADenseViewIsOneComponent) {
  PointCloudSoA c;
  for (int i = 0; i < 300; ++i)
    for (int j = 0; j < 300; ++j) push(c, 0.4 + 0.0007 * i, -0.1 + 0.0007 * j, 0.3 + 0.0001 * ((i * j) % 7));
  push(c, 0.0, 0.0, 0.0);  // and a stray point on the robot
  EXPECT_EQ(largest_cluster(c, 0.02).size(), 90000u);
}

TEST(LargestCluster, ExactWhenTheCloudSpansMoreCubesThanTheHashKeyHolds) {
  // A 10 µm gap over 60 m: 1.2e7 cubes an axis, more than the key's 2^21, so cubes 2^21 apart share a
  // key. Two tight groups that collide that way must stay apart, and a stray point far away falls off.
  const double gap = 1e-5, cube = gap / 2, wrap = cube * 2097152.0;
  PointCloudSoA c;
  for (int i = 0; i < 5; ++i) push(c, 1e-6 * i, 0, 0);  // 5 points within 4 µm
  for (int i = 0; i < 3; ++i) push(c, wrap + 1e-6 * i, 0, 0);  // 3 points a key-wrap away
  push(c, 60.0, 0, 0);
  const PointCloudSoA kept = largest_cluster(c, gap);
  EXPECT_EQ(kept.size(), 5u);
  EXPECT_EQ(kept.x, brute_force_largest(c, gap).x);
}

}  // namespace
}  // namespace contactfuse
