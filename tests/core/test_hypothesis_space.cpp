#include <gtest/gtest.h>

#include "contactfuse/core/hypothesis_space.hpp"
#include "test_util.hpp"

namespace contactfuse {
namespace {

using test::cloud;

TEST(HypothesisSpace, CloudReplacesItsSourceEntriesOnlyInItsVoxels) {
  // Rule 3.
  HypothesisSpace space(0.01);
  space.add_cloud(cloud("a", 0.0, {{0.005, 0, 0, 0.4}, {0.105, 0, 0, 0.3}}));
  space.add_cloud(cloud("b", 0.1, {{0.005, 0, 0, 0.5}}));
  space.add_cloud(cloud("a", 0.2, {{0.005, 0, 0, 0.2}}));
  EXPECT_EQ(space.voxel_count(), 2u);
  EXPECT_EQ(space.entry_count(), 3u);
  const auto v = space.voxel_at({0.001, 0.002, 0.003});
  ASSERT_TRUE(v);
  ASSERT_EQ(v->entries.size(), 2u);
  EXPECT_EQ(v->entries[0].source, "a");
  EXPECT_DOUBLE_EQ(v->entries[0].likelihood, 0.2);
  EXPECT_DOUBLE_EQ(v->entries[0].t_s, 0.2);
  EXPECT_EQ(v->entries[1].source, "b");
  EXPECT_DOUBLE_EQ(v->fused_likelihood, 1.0 - 0.8 * 0.5);  // Eq. 4.14
  const auto other = space.voxel_at({0.109, 0, 0});
  ASSERT_TRUE(other) << "a's older entry in another voxel remains";
  EXPECT_DOUBLE_EQ(other->entries.at(0).likelihood, 0.3);
  EXPECT_DOUBLE_EQ(other->entries.at(0).t_s, 0.0);
  EXPECT_DOUBLE_EQ(other->centre_m.x(), 0.105);
}

TEST(HypothesisSpace, NoisyOrOverThreeSourcesAndCandidateRules) {
  // Rule 8: H = 1 − (1 − 0.5)(1 − 0.2)(1 − 0.5) = 0.8.
  HypothesisSpace space;
  space.add_cloud(cloud("tactile", 0, {{0, 0, 0, 0.5}, {1, 0, 0, 0.9}}));
  space.add_cloud(cloud("ft", 0, {{0, 0, 0, 0.2}}));
  space.add_cloud(cloud("sim", 0, {{0, 0, 0, 0.5}, {2, 0, 0, 0.5}}, HypothesisType::kSupport));
  space.add_cloud(cloud("free", 0, {{1, 0, 0, 0.1}}, HypothesisType::kNull));
  const auto both = space.voxel_at({0, 0, 0});
  ASSERT_TRUE(both);
  EXPECT_NEAR(both->fused_likelihood, 0.8, 1e-15);
  EXPECT_TRUE(both->candidate);
  const auto vetoed = space.voxel_at({1, 0, 0});
  ASSERT_TRUE(vetoed);
  ASSERT_EQ(vetoed->entries.size(), 1u) << "null discards the regular entry it fuses with (rule 4)";
  EXPECT_NEAR(vetoed->fused_likelihood, 0.1, 1e-15);
  EXPECT_FALSE(vetoed->candidate) << "null is never a contact";
  const auto support_only = space.voxel_at({2, 0, 0});
  ASSERT_TRUE(support_only);
  EXPECT_FALSE(support_only->candidate) << "support alone is discarded";
  EXPECT_EQ(support_only->entries.at(0).type, HypothesisType::kSupport);

  // The whole-space listing agrees with the voxel-by-voxel one.
  const auto all = space.voxels();
  ASSERT_EQ(all.size(), space.voxel_count());
  std::size_t candidates = 0;
  for (const auto& v : all) {
    const auto one = space.voxel_at(v.centre_m);
    ASSERT_TRUE(one);
    EXPECT_EQ(one->index, v.index);
    EXPECT_EQ(one->fused_likelihood, v.fused_likelihood);
    EXPECT_EQ(one->candidate, v.candidate);
    candidates += v.candidate;
  }
  EXPECT_EQ(candidates, 1u) << "only the tactile + ft voxel";
}

TEST(HypothesisSpace, ExpiryDropsOldEntriesThenEmptyVoxels) {
  // Rule 5: gone when now − t > timeout; exactly the timeout stays.
  HypothesisSpace space;
  space.add_cloud(cloud("a", 0.0, {{0, 0, 0, 0.5}, {1, 0, 0, 0.5}}));
  space.add_cloud(cloud("b", 0.5, {{0, 0, 0, 0.5}}));
  space.expire(1.0, 1.0);
  EXPECT_EQ(space.entry_count(), 3u);
  space.expire(1.25, 1.0);
  EXPECT_EQ(space.entry_count(), 1u);
  EXPECT_EQ(space.voxel_count(), 1u);
  EXPECT_FALSE(space.voxel_at({1, 0, 0}));
  const auto v = space.voxel_at({0, 0, 0});
  ASSERT_TRUE(v);
  ASSERT_EQ(v->entries.size(), 1u);
  EXPECT_EQ(v->entries[0].source, "b");
  space.add_cloud(cloud("a", 1.3, {{1, 0, 0, 0.25}}));
  EXPECT_EQ(space.voxel_count(), 2u) << "an emptied voxel comes back with a new entry";
  space.expire(3.0, 1.0);
  EXPECT_EQ(space.voxel_count(), 0u);
  EXPECT_EQ(space.entry_count(), 0u);
}

TEST(HypothesisSpace, CompactionKeepsTheLiveVoxelsFindable) {
  HypothesisSpace space(0.01);
  HypothesisCloud old_cloud, new_cloud;
  old_cloud.source = "old";
  new_cloud.source = "new";
  new_cloud.t_s = 5.0;
  for (int i = 0; i < 5000; ++i) old_cloud.push_back(0.01 * (i + 0.5), 0.005, 0.005, 0.5);
  for (int i = 0; i < 100; ++i) new_cloud.push_back(0.01 * (i + 0.5), 1.005, 0.005, 0.25);
  space.add_cloud(old_cloud);
  space.add_cloud(new_cloud);
  space.expire(5.0, 1.0);  // 5000 dead slots out of 5100: compacts
  EXPECT_EQ(space.voxel_count(), 100u);
  EXPECT_EQ(space.slot_count(), 100u);
  for (int i = 0; i < 100; ++i) {
    const auto v = space.voxel_at({0.01 * (i + 0.5), 1.005, 0.005});
    ASSERT_TRUE(v) << i;
    EXPECT_DOUBLE_EQ(v->fused_likelihood, 0.25);
  }
}

TEST(HypothesisSpace, BadCloudsAreRejectedAndChangeNothing) {
  HypothesisSpace space;
  space.add_cloud(cloud("a", 0, {{0, 0, 0, 0.5}}));
  const auto expect_rejected = [&](const HypothesisCloud& c, const std::string& needle) {
    try {
      space.add_cloud(c);
      ADD_FAILURE() << "accepted a cloud that should fail with '" << needle << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_EQ(space.voxel_count(), 1u);
    EXPECT_EQ(space.entry_count(), 1u);
    EXPECT_EQ(space.source_names(), std::vector<std::string>{"a"});
    EXPECT_DOUBLE_EQ(space.voxel_at({0, 0, 0})->entries.at(0).likelihood, 0.5);
  };
  expect_rejected(cloud("b", 0, {{0, 0, 0, 0.9}, {0, 0, 0, 1.5}}), "point 1: likelihood 1.5 is outside [0, 1]");
  expect_rejected(cloud("b", 0, {{0, 0, 0, -0.1}}), "outside [0, 1]");
  expect_rejected(cloud("b", 0, {{0, std::nan(""), 0, 0.1}}), "point 0: coordinate is NaN or infinite");
  expect_rejected(cloud("b", 0, {{0, 0, 0, std::nan("")}}), "likelihood is NaN");
  expect_rejected(cloud("b", 0, {{0, 0, 0, 0.1}, {6000.0, 0, 0, 0.1}}), "point 1 at (6000, 0, 0) m is outside");
  expect_rejected(cloud("", 0, {{0, 0, 0, 0.1}}), "empty source");
  expect_rejected(cloud("b", INFINITY, {{0, 0, 0, 0.1}}), "time is NaN or infinite");
  HypothesisCloud short_p = cloud("b", 0, {{0, 0, 0, 0.1}, {1, 0, 0, 0.1}});
  short_p.likelihood.pop_back();
  expect_rejected(short_p, "2 points but 1 likelihoods");
  HypothesisCloud bad_force = cloud("b", 0, {{0, 0, 0, 0.1}});
  bad_force.fx_n = {1.0}, bad_force.fy_n = {INFINITY}, bad_force.fz_n = {0.0};
  expect_rejected(bad_force, "force is NaN, infinite or beyond");
  bad_force.fy_n = {2e12};
  expect_rejected(bad_force, "force is NaN, infinite or beyond ±1e+12 N");
  HypothesisCloud bad_type = cloud("b", 0, {{0, 0, 0, 0.1}});
  bad_type.type = static_cast<HypothesisType>(3);
  expect_rejected(bad_type, "cloud type 3 is not regular, support or null");
  bad_force.fy_n.clear();
  expect_rejected(bad_force, "1 force vectors");
  // A cloud of "a" that fails must not overwrite a's entry either.
  expect_rejected(cloud("a", 1, {{0, 0, 0, 0.9}, {0, 0, 0, 2.0}}), "outside [0, 1]");
}

TEST(HypothesisSpace, AtMost64Sources) {
  HypothesisSpace space;
  for (int s = 0; s < HypothesisSpace::kMaxSources; ++s) {
    std::string name = "s";
    name += std::to_string(s);  // not "s" + …: GCC 12 warns falsely there (-Wrestrict, PR 105329)
    space.add_cloud(cloud(name, 0, {{0, 0, 0.01 * (s + 0.5), 0.1}}));
  }
  EXPECT_THROW(space.add_cloud(cloud("one_too_many", 0, {{0, 0, 0, 0.1}})), InputError);
  EXPECT_EQ(space.source_names().size(), 64u);
  EXPECT_EQ(space.voxel_count(), 64u);
  EXPECT_THROW(HypothesisSpace(0.0), InputError);
  EXPECT_THROW(HypothesisSpace(std::nan("")), InputError);
}

// A row of n points along x, one a voxel (1 cm voxels), from voxel `first` on.
HypothesisCloud row(const std::string& source, double t, int first, int n, double likelihood = 0.5) {
  HypothesisCloud c;
  c.source = source;
  c.t_s = t;
  for (int i = first; i < first + n; ++i) c.push_back(0.01 * (i + 0.5), 0.005, 0.005, likelihood);
  return c;
}

TEST(HypothesisSpace, ACloudOverThePointLimitIsRefusedWholeAndChangesNothing) {
  HypothesisSpace space(0.01, {.max_cloud_points = 100, .max_voxels = 1000});
  space.add_cloud(row("a", 0, 0, 100));  // exactly at the limit: accepted
  try {
    space.add_cloud(row("b", 1, 0, 101));
    ADD_FAILURE() << "a cloud of 101 points passed a limit of 100";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "cloud of 101 points is over the limit of 100 points a cloud (max_cloud_points)");
  }
  EXPECT_EQ(space.voxel_count(), 100u);
  EXPECT_EQ(space.entry_count(), 100u);
  EXPECT_EQ(space.source_names(), std::vector<std::string>{"a"}) << "the refused cloud's source was not registered";
}

TEST(HypothesisSpace, ACloudThatWouldPassTheVoxelLimitIsRefusedAndChangesNothing) {
  HypothesisSpace space(0.01, {.max_cloud_points = 1000, .max_voxels = 150});
  space.add_cloud(row("a", 0, 0, 100));
  // 60 points: 40 in a's voxels (hits, no new voxel) and 20 new ones → 120 voxels, under the limit.
  space.add_cloud(row("b", 0.1, 60, 60));
  EXPECT_EQ(space.voxel_count(), 120u);
  space.add_cloud(row("c", 0.2, 100, 31));  // 20 hits and 11 new voxels: 131
  try {
    space.add_cloud(row("c", 0.3, 125, 36));  // 6 hits and 30 new: 161
    ADD_FAILURE() << "a cloud took the space past 150 voxels";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "cloud would add 30 voxels to the 131 held, over the limit of 150 voxels (max_voxels)");
  }
  EXPECT_EQ(space.voxel_count(), 131u);
  EXPECT_EQ(space.entry_count(), 100u + 60u + 31u);
  EXPECT_FALSE(space.voxel_at({0.01 * 140.5, 0.005, 0.005}));
  const auto v = space.voxel_at({0.01 * 128.5, 0.005, 0.005});
  ASSERT_TRUE(v);
  ASSERT_EQ(v->entries.size(), 1u);
  EXPECT_DOUBLE_EQ(v->entries[0].t_s, 0.2) << "the refused cloud did not overwrite c's entries";
  space.add_cloud(row("c", 0.3, 131, 19));  // up to the limit exactly
  EXPECT_EQ(space.voxel_count(), 150u);
}

TEST(HypothesisSpace, EmptiedSlotsAreCompactedAwayBeforeTheVoxelLimitRefusesACloud) {
  // 90 voxels expire; their slots stay until compaction. A cloud of 80 new voxels fits the live
  // count (10 + 80 ≤ 100) but not the slots (100 + 80): the space compacts and takes it.
  HypothesisSpace space(0.01, {.max_cloud_points = 1000, .max_voxels = 100});
  space.add_cloud(row("old", 0, 0, 90));
  space.add_cloud(row("new", 5, 200, 10, 0.25));
  space.expire(5.0, 1.0);  // 90 dead slots against 10 live: fewer than the compaction minimum, so kept
  ASSERT_EQ(space.voxel_count(), 10u);
  const std::size_t slots_before = space.slot_count();
  space.add_cloud(row("new", 5.5, 300, 80, 0.3));
  EXPECT_EQ(space.voxel_count(), 90u);
  EXPECT_EQ(space.slot_count(), 90u) << "slots before: " << slots_before;
  const auto kept = space.voxel_at({0.01 * 205.5, 0.005, 0.005});
  ASSERT_TRUE(kept);
  EXPECT_DOUBLE_EQ(kept->fused_likelihood, 0.25);
  const auto added = space.voxel_at({0.01 * 379.5, 0.005, 0.005});
  ASSERT_TRUE(added);
  EXPECT_DOUBLE_EQ(added->fused_likelihood, 0.3);
  EXPECT_THROW(space.add_cloud(row("new", 5.6, 400, 11)), InputError) << "90 + 11 > 100";
}

TEST(HypothesisSpace, ACloudBackInEmptiedSlotsCountsAsNewAndARefusalDoesNotCompact) {
  // 90 emptied slots and 10 live voxels; a cloud over the 90 emptied voxels and one more brings 91
  // voxels back: 101 > 100. Refused before anything moves: the slots are not compacted either.
  HypothesisSpace space(0.01, {.max_cloud_points = 1000, .max_voxels = 100});
  space.add_cloud(row("old", 0, 0, 90));
  space.add_cloud(row("new", 5, 200, 10));
  space.expire(5.0, 1.0);
  ASSERT_EQ(space.slot_count(), 100u);
  try {
    space.add_cloud(row("new", 5.5, 0, 91));
    ADD_FAILURE() << "101 voxels passed a limit of 100";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "cloud would add 91 voxels to the 10 held, over the limit of 100 voxels (max_voxels)");
  }
  EXPECT_EQ(space.slot_count(), 100u);
  EXPECT_EQ(space.voxel_count(), 10u);
  space.add_cloud(row("new", 5.5, 0, 90));  // exactly 100: taken
  EXPECT_EQ(space.voxel_count(), 100u);
}

TEST(HypothesisSpace, TheVoxelLimitCountsWhatSurvivesTheCloudsOwnExpiryAndReplacement) {
  HypothesisSpace space(0.01, {.max_cloud_points = 1000, .max_voxels = 100});
  space.add_cloud(row("old", 0, 0, 90));
  space.add_cloud(row("fresh", 4.5, 200, 10));
  // At t = 5 with a 1 s timeout old's 90 voxels expire first: 10 kept and 80 added.
  space.add_cloud(row("fresh", 5, 300, 80), HypothesisSpace::Expiry{5.0, 1.0});
  EXPECT_EQ(space.voxel_count(), 90u);
  // Without that expiry the same cloud is refused: 100 held, 20 more.
  HypothesisSpace held(0.01, {.max_cloud_points = 1000, .max_voxels = 100});
  held.add_cloud(row("a", 0, 0, 100));
  EXPECT_THROW(held.add_cloud(row("b", 0.1, 100, 20)), InputError);
  // A cloud that replaces its source's 100 voxels with 100 others fits (rule 7 removes them first);
  // the same cloud without replace does not.
  HypothesisCloud other = row("a", 0.2, 500, 100);
  EXPECT_THROW(held.add_cloud(other), InputError);
  other.replace = true;
  held.add_cloud(other);
  EXPECT_EQ(held.voxel_count(), 100u);
  EXPECT_TRUE(held.voxel_at({0.01 * 500.5, 0.005, 0.005}));
  EXPECT_FALSE(held.voxel_at({0.005, 0.005, 0.005}));
}

TEST(HypothesisSpace, LimitsAreValidated) {
  EXPECT_THROW(HypothesisSpace(0.01, {.max_cloud_points = 0}), InputError);
  EXPECT_THROW(HypothesisSpace(0.01, {.max_voxels = 0}), InputError);
  EXPECT_THROW(HypothesisSpace(0.01, {.max_voxels = std::size_t{1} << 32}), InputError);
  EXPECT_NO_THROW(HypothesisSpace(0.01, {.max_voxels = (std::size_t{1} << 32) - 2}));
  EXPECT_EQ(HypothesisSpace(0.01, {.max_cloud_points = 7}).limits().max_cloud_points, 7u);
}

/// n points on a 1 mm lattice, rows of 1,000 along x 1 mm apart along y, likelihood 0.3.
HypothesisCloud lattice_cloud(const std::string& source, std::size_t n) {
  HypothesisCloud c;
  c.source = source;
  c.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t column = i % 1000, row = i / 1000 % 1000, layer = i / 1000000;  // lattice indices
    c.push_back(0.001 * static_cast<double>(column), 0.001 * static_cast<double>(row),
                0.001 * static_cast<double>(layer), 0.3);
  }
  return c;
}

TEST(HypothesisSpace, ACloudPastTheKeptScratchGivesItBackFusedOrRefused) {
  // The scratch of a stream's clouds stays for the next one (a steady stream allocates nothing,
  // tests/alloc/); one cloud over kept_scratch_points must not keep ~150 bytes a point for the run.
  HypothesisSpace::Limits limits;
  EXPECT_EQ(limits.kept_scratch_points, std::size_t{1} << 21) << "the documented default";
  limits.kept_scratch_points = 20000;  // a small bound, so that the test's clouds stay small
  const HypothesisCloud small = lattice_cloud("a", 5000);
  const HypothesisCloud huge = lattice_cloud("a", limits.kept_scratch_points + 1);
  HypothesisSpace space(0.005, limits);
  space.add_cloud(small);
  const std::size_t kept = space.scratch_bytes();
  EXPECT_GE(kept, 5000u * 12) << "a small cloud's scratch stays (at least its keys)";
  space.add_cloud(huge);
  EXPECT_EQ(space.scratch_bytes(), 0u) << "the huge cloud was fused and gave its scratch back";
  EXPECT_GT(space.voxel_count(), 800u);
  space.add_cloud(small);
  EXPECT_GT(space.scratch_bytes(), 0u) << "the next small cloud keeps its scratch again";

  limits.max_voxels = 500;  // the small cloud's 200 voxels fit, the huge one's 1,000 do not
  HypothesisSpace limited(0.005, limits);
  limited.add_cloud(small);
  EXPECT_THROW(limited.add_cloud(huge), InputError);  // over max_voxels, after it was voxelized
  EXPECT_EQ(limited.scratch_bytes(), 0u) << "refused, and its scratch given back too";
}

}  // namespace
}  // namespace contactfuse
