#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "grid/morton.hpp"
#include "grid/radix_sort.hpp"
#include "test_util.hpp"
#include "grid/voxelize.hpp"

namespace contactfuse::kernels {
namespace {

CloudSpans spans(const HypothesisCloud& c) { return {c.x_m, c.y_m, c.z_m, c.likelihood, c.fx_n, c.fy_n, c.fz_n}; }

TEST(Voxelize, MergesPointsOfOneVoxelKeepingMassAndCapsAtOne) {
  // Rule 2: 0.3 + 0.4 in voxel (0,0,0); 0.7 + 0.6 capped to 1 in voxel (-1,0,0); 0.2 alone in (2,0,0).
  HypothesisCloud c;
  c.push_back(0.001, 0.001, 0.001, 0.3);
  c.push_back(-0.004, 0.002, 0.003, 0.7);
  c.push_back(0.004, 0.0049, 0.0, 0.4);
  c.push_back(0.011, 0.0, 0.0, 0.2);
  c.push_back(-0.0001, 0.0, 0.0, 0.6);
  VoxelizedCloud out;
  VoxelizeScratch scratch;
  ASSERT_EQ(voxelize_cloud(spans(c), 0.005, out, scratch), kAllInRange);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(std::is_sorted(out.codes.begin(), out.codes.end()));
  const auto at = [&](std::int32_t x) {
    const auto it = std::find(out.codes.begin(), out.codes.end(), encode_morton(x, 0, 0));
    EXPECT_NE(it, out.codes.end());
    return out.likelihood[static_cast<std::size_t>(it - out.codes.begin())];
  };
  EXPECT_DOUBLE_EQ(at(0), 0.7);
  EXPECT_DOUBLE_EQ(at(-1), 1.0);
  EXPECT_DOUBLE_EQ(at(2), 0.2);
  EXPECT_TRUE(out.fx.empty());
}

TEST(Voxelize, ForceIsLikelihoodWeightedMeanAndPlainMeanWithoutWeight) {
  HypothesisCloud c;
  c.push_back(0.001, 0.0, 0.0, 0.25, 4.0, 0.0, -1.0);
  c.push_back(0.002, 0.0, 0.0, 0.75, 0.0, 8.0, -1.0);
  c.push_back(1.001, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0);  // zero weight: plain mean of the two
  c.push_back(1.002, 0.0, 0.0, 0.0, 4.0, 2.0, 0.0);
  VoxelizedCloud out;
  VoxelizeScratch scratch;
  ASSERT_EQ(voxelize_cloud(spans(c), 0.005, out, scratch), kAllInRange);
  ASSERT_EQ(out.size(), 2u);
  const std::size_t near = out.codes[0] == encode_morton(0, 0, 0) ? 0 : 1, far = 1 - near;
  EXPECT_DOUBLE_EQ(out.fx[near], 1.0);
  EXPECT_DOUBLE_EQ(out.fy[near], 6.0);
  EXPECT_DOUBLE_EQ(out.fz[near], -1.0);
  EXPECT_DOUBLE_EQ(out.fx[far], 3.0);
  EXPECT_DOUBLE_EQ(out.fy[far], 1.0);
}

TEST(Voxelize, ReportsTheFirstOutOfRangePoint) {
  HypothesisCloud c;
  for (int i = 0; i < 10000; ++i) c.push_back(0.001 * i, 0.0, 0.0, 0.1);
  c.x_m[7000] = 1e7;  // beyond ±5242.88 m at 5 mm
  c.y_m[9000] = -1e9;
  VoxelizedCloud out;
  VoxelizeScratch scratch;
  EXPECT_EQ(test::in_arena(2, [&] { return voxelize_cloud(spans(c), 0.005, out, scratch); }), 7000u);
  EXPECT_EQ(test::in_arena(1, [&] { return voxelize_cloud(spans(c), 0.005, out, scratch); }), 7000u);
}

TEST(Voxelize, SameOutputBitForBitWithOneAndTwoThreads) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> pos(-0.2, 0.2), p(0.0, 0.2), f(-5.0, 5.0);
  HypothesisCloud c;
  for (int i = 0; i < 200000; ++i) c.push_back(pos(rng), pos(rng), pos(rng) * 0.1, p(rng), f(rng), f(rng), f(rng));
  VoxelizedCloud a, b;
  VoxelizeScratch sa, sb;
  test::in_arena(1, [&] { return voxelize_cloud(spans(c), 0.005, a, sa); });
  test::in_arena(2, [&] { return voxelize_cloud(spans(c), 0.005, b, sb); });
  ASSERT_GT(a.size(), 10000u);
  EXPECT_EQ(a.codes, b.codes);
  EXPECT_EQ(a.likelihood, b.likelihood);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fz, b.fz);
}

TEST(Voxelize, CodesEqualTheVoxelRuleOnBoundariesAndRandomPoints) {
  // The kernel multiplies by 1/v; the contract is floor(p / v). Points on and next to voxel faces,
  // at several voxel sizes, must land exactly where voxel_index_of puts them.
  std::mt19937_64 rng(11);
  for (const double v : {0.005, 0.001, 0.01, 0.1, 0.003, 1.0 / 3.0}) {
    HypothesisCloud c;
    std::uniform_int_distribution<int> k(-200000, 200000);
    std::uniform_real_distribution<double> u(-1000.0, 1000.0);
    for (int i = 0; i < 20000; ++i) {
      const double face = k(rng) * v;
      const double x = i % 4 == 0   ? face
                       : i % 4 == 1 ? std::nextafter(face, -1e9)
                       : i % 4 == 2 ? std::nextafter(face, 1e9)
                                    : u(rng);
      c.push_back(x, -x, x * 0.5, 0.1);
    }
    VoxelizedCloud out;
    VoxelizeScratch scratch;
    ASSERT_EQ(voxelize_cloud(spans(c), v, out, scratch), kAllInRange);
    std::vector<std::uint64_t> want;
    for (std::size_t i = 0; i < c.size(); ++i) {
      VoxelIndex idx;
      ASSERT_TRUE(voxel_index_of(c.x_m[i], v, idx.x) && voxel_index_of(c.y_m[i], v, idx.y) &&
                  voxel_index_of(c.z_m[i], v, idx.z));
      want.push_back(encode_morton(idx));
    }
    std::sort(want.begin(), want.end());
    want.erase(std::unique(want.begin(), want.end()), want.end());
    EXPECT_EQ(out.codes, want) << "voxel " << v;
  }
}

TEST(Voxelize, KeysAtTheEdgesOfTheGridFollowTheScalarRule) {
  // The vector path (two points a step) and the scalar tail must agree with voxel_index_of at the
  // range's ends, in either lane, and report the first point off the grid.
  const double v = 0.005;
  const double lo = static_cast<double>(kVoxelIndexMin) * v, hi = (static_cast<double>(kVoxelIndexMax) + 1.0) * v;
  const std::vector<double> edge = {
      lo, std::nextafter(lo, 0.0), std::nextafter(hi, 0.0), -0.0, 0.0, std::nextafter(0.0, -1.0),
      v,  std::nextafter(v, 0.0)};
  for (std::size_t lane = 0; lane < 3; ++lane) {
    HypothesisCloud c;
    for (std::size_t i = 0; i < lane; ++i) c.push_back(0.001, 0.002, 0.003, 0.1);  // shifts the lanes
    for (const double x : edge) c.push_back(x, -x * 0.5, x, 0.1);
    std::vector<CodeIndex> keys;
    ASSERT_EQ(voxel_keys(spans(c), v, keys), kAllInRange) << "lane shift " << lane;
    for (std::size_t i = 0; i < c.size(); ++i) {
      VoxelIndex k;
      ASSERT_TRUE(voxel_index_of(c.x_m[i], v, k.x) && voxel_index_of(c.y_m[i], v, k.y) &&
                  voxel_index_of(c.z_m[i], v, k.z));
      EXPECT_EQ(keys[i].code, encode_morton(k)) << "point " << i << ", lane shift " << lane;
      EXPECT_EQ(keys[i].index, i);
    }
    for (const double bad : {hi, std::nextafter(lo, -1e9)}) {
      HypothesisCloud d = c;
      d.push_back(0.0, 0.0, 0.0, 0.1);
      d.push_back(0.0, 0.0, 0.0, 0.1);
      d.z_m[lane + 1] = bad;  // one lane of a pair, or the other
      EXPECT_EQ(voxel_keys(spans(d), v, keys), lane + 1) << "lane shift " << lane;
    }
  }
}

TEST(RadixSort, MatchesStableSortOnRandomCodesWithDuplicates) {
  // Below and above kRadixPartitionCutoff (the partitioned path), uniform and skewed codes (most keys
  // in one part of the partition), with 1 and 2 threads.
  std::mt19937_64 rng(4);
  for (const std::size_t n : {std::size_t{50000}, std::size_t{300000}})
    for (const int bits : {3, 9, 20, 63})
      for (const bool skewed : {false, true})
        for (const int threads : {1, 2}) {
          std::vector<CodeIndex> keys(n);
          for (std::uint32_t i = 0; i < keys.size(); ++i) {
            const std::uint64_t code = rng() >> (64 - bits);
            keys[i] = {skewed && i % 10 != 0 ? code & ((std::uint64_t{1} << (bits / 2)) - 1) : code, i};
          }
          std::vector<CodeIndex> expected = keys, buffer;
          std::stable_sort(expected.begin(), expected.end(),
                           [](const CodeIndex& a, const CodeIndex& b) { return a.code < b.code; });
          test::in_arena(threads, [&] { radix_sort_by_code(keys, buffer); });
          for (std::size_t i = 0; i < keys.size(); ++i) {
            ASSERT_EQ(keys[i].code, expected[i].code)
                << n << " keys, " << bits << " bits, skewed " << skewed << ", at " << i;
            ASSERT_EQ(keys[i].index, expected[i].index)
                << n << " keys, " << bits << " bits, skewed " << skewed << ", at " << i;
          }
        }
}

}  // namespace
}  // namespace contactfuse::kernels
