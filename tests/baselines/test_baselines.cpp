// The benchmark baselines must compute what contactfuse computes, or the speed ratios in bench/ would
// compare different work: PCL's Euclidean clusters at a 26-adjacency tolerance against the union-find,
// and the seed's OctoMap-and-list fusion against the hypothesis space.
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "contactfuse/core/hypothesis_space.hpp"
#include "grid/morton.hpp"
#include "baselines/pcl_cluster_baseline.hpp"
#include "baselines/seed_octree_baseline.hpp"
#include "fusion/union_find.hpp"

namespace contactfuse {
namespace {

constexpr double kV = 0.005;

struct Voxels {
  std::vector<double> x, y, z;
  std::vector<std::uint64_t> codes;
};

Voxels random_voxels(std::size_t n, int side, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> k(-side / 2, side / 2);
  std::set<std::uint64_t> seen;
  Voxels v;
  while (v.codes.size() < n) {
    const int a = k(rng), b = k(rng), c = k(rng);
    if (!seen.insert(kernels::encode_morton(a, b, c)).second) continue;
    v.codes.push_back(kernels::encode_morton(a, b, c));
    v.x.push_back((a + 0.5) * kV), v.y.push_back((b + 0.5) * kV), v.z.push_back((c + 0.5) * kV);
  }
  return v;
}

TEST(Baselines, PclClustersAreTheUnionFindComponents) {
  // Any tolerance strictly between √3·v (corner neighbours) and 2·v (the next voxel but one) is
  // 26-adjacency on the grid: both ends of that range (less PCL's float rounding) and its middle.
  for (const double tolerance : {1.74 * kV, 1.866 * kV, 1.99 * kV})
    for (const auto& [n, side] : {std::pair{3000, 20}, std::pair{20000, 60}}) {
      const Voxels v = random_voxels(static_cast<std::size_t>(n), side, static_cast<std::uint64_t>(side));
      std::vector<int> pcl;
      const std::size_t clusters = bench::pcl_euclidean_clusters(v.x, v.y, v.z, tolerance, pcl);
      std::vector<std::uint32_t> roots(v.codes.size());
      kernels::label_26_connected(v.codes, roots);
      // Same partition: the map between labels is a bijection.
      std::map<int, std::uint32_t> forward;
      std::map<std::uint32_t, int> backward;
      for (std::size_t i = 0; i < roots.size(); ++i) {
        ASSERT_TRUE(forward.emplace(pcl[i], roots[i]).first->second == roots[i])
            << "voxel " << i << ", tolerance " << tolerance;
        ASSERT_TRUE(backward.emplace(roots[i], pcl[i]).first->second == pcl[i])
            << "voxel " << i << ", tolerance " << tolerance;
      }
      EXPECT_EQ(forward.size(), clusters);
      EXPECT_GT(clusters, 1u);
    }
}

TEST(Baselines, SeedOctreeFusesLikeTheHypothesisSpace) {
  // Distinct voxels per cloud, so the seed's per-point replacement and our per-voxel merge agree.
  const Voxels a = random_voxels(4000, 40, 1), b = random_voxels(4000, 40, 2);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> p(0.0, 1.0);
  std::vector<double> pa(a.x.size()), pb(b.x.size());
  for (auto& q : pa) q = p(rng);
  for (auto& q : pb) q = p(rng);

  bench::SeedOctreeIntegrator seed(kV);
  seed.add_cloud(a.x.data(), a.y.data(), a.z.data(), pa.data(), pa.size(), 0, 0.0);
  seed.add_cloud(b.x.data(), b.y.data(), b.z.data(), pb.data(), pb.size(), 1, 0.5);
  HypothesisSpace space(kV);
  HypothesisCloud ca{"a", HypothesisType::kRegular, 0.0, a.x, a.y, a.z, pa, {}, {}, {}};
  HypothesisCloud cb{"b", HypothesisType::kRegular, 0.5, b.x, b.y, b.z, pb, {}, {}, {}};
  space.add_cloud(ca);
  space.add_cloud(cb);
  EXPECT_EQ(seed.size(), space.voxel_count());

  std::vector<double> cx, cy, cz, h;
  seed.fused_above(0.3, cx, cy, cz, h);
  std::size_t above = 0;
  for (const auto& voxel : space.voxels()) {
    const auto state = space.voxel_at(voxel.centre_m);
    ASSERT_TRUE(state);
    EXPECT_EQ(state->fused_likelihood, voxel.fused_likelihood);
    above += voxel.fused_likelihood >= 0.3;
  }
  EXPECT_EQ(h.size(), above);
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto state = space.voxel_at({cx[i], cy[i], cz[i]});
    ASSERT_TRUE(state) << i;
    EXPECT_NEAR(state->fused_likelihood, h[i], 1e-15);
  }

  seed.expire(1.2, 1.0);  // a's entries are 1.2 s old
  space.expire(1.2, 1.0);
  EXPECT_EQ(seed.size(), space.voxel_count());
}

}  // namespace
}  // namespace contactfuse
