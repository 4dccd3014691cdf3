// reduce_by_slot must form the voxels the sort would have formed, bit for bit (in slot order when
// partitioned, else in the order of their first points), and leave its slot map as it found it; the partitioned path (from kSlotReducePartitionCutoff points)
// must agree with the serial one, with 1 and 2 threads.
#include <algorithm>
#include <map>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "grid/hash_index.hpp"
#include "grid/reduce_by_slot.hpp"
#include "grid/voxelize.hpp"
#include "test_util.hpp"

namespace contactfuse::kernels {
namespace {

CloudSpans spans(const HypothesisCloud& c) { return {c.x_m, c.y_m, c.z_m, c.likelihood, c.fx_n, c.fy_n, c.fz_n}; }

HypothesisCloud random_cloud(std::size_t n, double side_m, bool with_force, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-side_m / 2, side_m / 2), p(0.0, 0.6), f(-3.0, 3.0);
  HypothesisCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    // Some points carry no weight, so that a voxel of only those takes the plain mean of its forces.
    const double w = i % 7 == 0 ? 0.0 : p(rng);
    if (with_force) {
      c.push_back(pos(rng), pos(rng), pos(rng), w, f(rng), f(rng), f(rng));
    } else {
      c.push_back(pos(rng), pos(rng), pos(rng), w);
    }
  }
  return c;
}

struct Case {
  std::size_t points;
  double side_m;
  bool with_force;
};

TEST(ReduceBySlot, SameVoxelsAsTheSortBitForBit) {
  std::mt19937_64 rng(8);
  // Serial and partitioned, dense (many points a voxel) and sparse, with and without force.
  for (const Case& k : {Case{2000, 0.05, false}, Case{2000, 0.5, true}, Case{120000, 0.2, false},
                        Case{120000, 0.6, true}, Case{kSlotReducePartitionCutoff, 0.1, true}}) {
    const HypothesisCloud c = random_cloud(k.points, k.side_m, k.with_force, k.points);
    VoxelizedCloud sorted;
    VoxelizeScratch vs;
    ASSERT_EQ(voxelize_cloud(spans(c), 0.005, sorted, vs), kAllInRange);
    // The grid: every voxel a slot, numbered at random among spare slots; a tenth of the points
    // are skipped (their voxel "new"), and the reference drops them too.
    const std::size_t slot_count = 3 * sorted.size() + 5;
    std::vector<std::uint32_t> numbering(slot_count);
    std::iota(numbering.begin(), numbering.end(), 0u);
    std::shuffle(numbering.begin(), numbering.end(), rng);
    std::map<std::uint64_t, std::uint32_t> slot_of_code;
    for (std::size_t j = 0; j < sorted.size(); ++j) slot_of_code[sorted.codes[j]] = numbering[j];
    std::vector<CodeIndex> keys;
    ASSERT_EQ(voxel_keys(spans(c), 0.005, keys), kAllInRange);
    std::vector<std::uint32_t> point_slot(c.size());
    HypothesisCloud kept;  // the reference: only the points not skipped
    for (std::size_t i = 0; i < c.size(); ++i) {
      const bool skip = i % 10 == 3;
      point_slot[i] = skip ? kNoSlot : slot_of_code.at(keys[i].code);
      if (skip) continue;
      if (k.with_force) {
        kept.push_back(c.x_m[i], c.y_m[i], c.z_m[i], c.likelihood[i], c.fx_n[i], c.fy_n[i], c.fz_n[i]);
      } else {
        kept.push_back(c.x_m[i], c.y_m[i], c.z_m[i], c.likelihood[i]);
      }
    }
    VoxelizedCloud want;
    ASSERT_EQ(voxelize_cloud(spans(kept), 0.005, want, vs), kAllInRange);
    std::map<std::uint32_t, std::size_t> want_at_slot;
    for (std::size_t j = 0; j < want.size(); ++j) want_at_slot[slot_of_code.at(want.codes[j])] = j;

    for (const int threads : {1, 2}) {
      std::vector<std::uint32_t> local_of_slot(slot_count, kNoSlot);
      SlotVoxels got;
      SlotReduceScratch scratch;
      test::in_arena(threads, [&] {
        reduce_by_slot(point_slot, spans(c), slot_count, local_of_slot, got, scratch);
        return 0;
      });
      const std::string what = std::to_string(k.points) + " points, " + std::to_string(threads) + " threads";
      ASSERT_EQ(got.size(), want.size()) << what;
      if (k.points >= kSlotReducePartitionCutoff) {
        EXPECT_TRUE(std::is_sorted(got.slots.begin(), got.slots.end())) << what << ": partitioned, slots ascending";
      } else {  // serial: in the order of each voxel's first point
        std::map<std::uint32_t, std::size_t> first;
        for (std::size_t i = 0; i < point_slot.size(); ++i)
          if (point_slot[i] != kNoSlot) first.emplace(point_slot[i], i);
        for (std::size_t j = 1; j < got.size(); ++j)
          ASSERT_LT(first.at(got.slots[j - 1]), first.at(got.slots[j])) << what;
      }
      EXPECT_TRUE(std::all_of(local_of_slot.begin(), local_of_slot.end(), [](std::uint32_t l) { return l == kNoSlot; }))
          << what << ": the slot map is left as it was found";
      EXPECT_EQ(got.fx.size(), k.with_force ? got.size() : 0u) << what;
      for (std::size_t j = 0; j < got.size(); ++j) {
        const auto it = want_at_slot.find(got.slots[j]);
        ASSERT_NE(it, want_at_slot.end()) << what << ", slot " << got.slots[j];
        const std::size_t w = it->second;
        ASSERT_EQ(got.likelihood[j], want.likelihood[w]) << what << ", slot " << got.slots[j];  // bit for bit
        if (k.with_force) {
          ASSERT_EQ(got.fx[j], want.fx[w]) << what << ", slot " << got.slots[j];
          ASSERT_EQ(got.fy[j], want.fy[w]) << what << ", slot " << got.slots[j];
          ASSERT_EQ(got.fz[j], want.fz[w]) << what << ", slot " << got.slots[j];
        }
      }
    }
  }
}

TEST(ReduceBySlot, NoPointWithASlotGivesNoVoxel) {
  const HypothesisCloud c = random_cloud(50000, 0.2, false, 1);
  const std::vector<std::uint32_t> point_slot(c.size(), kNoSlot);
  std::vector<std::uint32_t> local_of_slot(1000, kNoSlot);
  SlotVoxels got;
  SlotReduceScratch scratch;
  reduce_by_slot(point_slot, spans(c), local_of_slot.size(), local_of_slot, got, scratch);
  EXPECT_EQ(got.size(), 0u);
  EXPECT_TRUE(got.likelihood.empty());
}

}  // namespace
}  // namespace contactfuse::kernels
