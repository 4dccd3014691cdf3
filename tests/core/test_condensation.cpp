#include <gtest/gtest.h>

#include "contactfuse/core/condensation.hpp"
#include "contactfuse/core/hypothesis_space.hpp"
#include "test_util.hpp"

namespace contactfuse {
namespace {

using test::cloud;

// One-metre voxels keep the hand computations readable: voxel (i, j, k) has centre (i+.5, j+.5, k+.5).
HypothesisSpace two_blobs() {
  HypothesisSpace space(1.0);
  space.add_cloud(cloud("tactile", 0, {{0.2, 0.2, 0.2, 0.5}, {5.2, 5.2, 5.2, 0.8}, {3.1, 0.1, 0.1, 0.05}}));
  HypothesisCloud ft = cloud("ft", 0, {{1.2, 0.2, 0.2, 0.25}});
  ft.fx_n = {0.0}, ft.fy_n = {0.0}, ft.fz_n = {-2.0};
  space.add_cloud(ft);
  return space;
}

TEST(Condensation, ClusterGivesOneContactPerConnectedComponent) {
  const auto contacts = condense(two_blobs(), {CondensationMethod::kCluster, std::nullopt});
  ASSERT_EQ(contacts.size(), 2u) << "(3,0,0) is below τ = 0.1 and does not bridge";
  const Contact& lone = contacts[0];  // mass 0.8 > 0.75
  EXPECT_DOUBLE_EQ(lone.mass, 0.8);
  EXPECT_DOUBLE_EQ(lone.likelihood, 0.8);
  EXPECT_EQ(lone.voxels, 1u);
  EXPECT_DOUBLE_EQ(lone.sigma_m, 0.0);
  EXPECT_TRUE(lone.position_m.isApprox(Eigen::Vector3d(5.5, 5.5, 5.5)));
  EXPECT_EQ(lone.sources, std::vector<std::string>{"tactile"});
  EXPECT_FALSE(lone.has_force);

  const Contact& pair = contacts[1];
  EXPECT_DOUBLE_EQ(pair.mass, 0.75);
  EXPECT_DOUBLE_EQ(pair.likelihood, 0.5);
  EXPECT_EQ(pair.voxels, 2u);
  EXPECT_NEAR(pair.position_m.x(), (0.5 * 0.5 + 0.25 * 1.5) / 0.75, 1e-15);
  EXPECT_NEAR(pair.position_m.y(), 0.5, 1e-15);
  const double dx0 = 0.5 - pair.position_m.x(), dx1 = 1.5 - pair.position_m.x();
  EXPECT_NEAR(pair.sigma_m, std::sqrt((0.5 * dx0 * dx0 + 0.25 * dx1 * dx1) / 0.75), 1e-15);
  EXPECT_EQ(pair.sources, (std::vector<std::string>{"ft", "tactile"}));
  ASSERT_TRUE(pair.has_force);
  EXPECT_TRUE(pair.force_n.isApprox(Eigen::Vector3d(0, 0, -2)));
}

TEST(Condensation, ClustersWithinTheMergeRadiusAreOneContact) {
  // Three pieces: (0,0,0)+(1,0,0) (centroid x ≈ 0.83), (3,0,0) two voxels past it (a gap of one voxel),
  // and (9,0,0) far away.
  HypothesisSpace space(1.0);
  space.add_cloud(
      cloud("a", 0, {{0.2, 0.2, 0.2, 0.5}, {1.2, 0.2, 0.2, 0.25}, {3.2, 0.2, 0.2, 0.4}, {9.2, 0.2, 0.2, 0.3}}));
  CondensationConfig seed{CondensationMethod::kCluster, std::nullopt};
  EXPECT_EQ(condense(space, seed).size(), 3u) << "the seed's components";
  CondensationConfig merged = seed;
  merged.merge_radius_m = 3.0;
  const auto contacts = condense(space, merged);
  ASSERT_EQ(contacts.size(), 2u) << "centroids 2.7 m apart merge; the one 5.5 m further does not";
  EXPECT_DOUBLE_EQ(contacts[0].mass, 1.15);
  EXPECT_EQ(contacts[0].voxels, 3u);
  EXPECT_NEAR(contacts[0].position_m.x(), (0.5 * 0.5 + 0.25 * 1.5 + 0.4 * 3.5) / 1.15, 1e-12);
  EXPECT_DOUBLE_EQ(contacts[0].likelihood, 0.5);
  EXPECT_TRUE(contacts[1].position_m.isApprox(Eigen::Vector3d(9.5, 0.5, 0.5)));
  // Single linkage: a chain of pieces each within the radius of the next is one contact.
  merged.merge_radius_m = 6.0;
  EXPECT_EQ(condense(space, merged).size(), 1u);
  merged.merge_radius_m = 2.0;
  EXPECT_EQ(condense(space, merged).size(), 3u) << "2.67 m between the first two centroids";
  merged.merge_radius_m = -1.0;
  EXPECT_THROW((void)condense(space, merged), InputError);
}

TEST(Condensation, CentroidGivesOneContactFromAllCandidates) {
  const auto contacts = condense(two_blobs(), {CondensationMethod::kCentroid, std::nullopt});
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_DOUBLE_EQ(contacts[0].mass, 1.55);
  EXPECT_EQ(contacts[0].voxels, 3u);
  EXPECT_NEAR(contacts[0].position_m.x(), (0.5 * 0.5 + 0.25 * 1.5 + 0.8 * 5.5) / 1.55, 1e-14);
  EXPECT_DOUBLE_EQ(contacts[0].likelihood, 0.8);
}

TEST(Condensation, ThresholdGivesOneContactPerVoxelAboveTau) {
  const auto seed_default = condense(two_blobs(), {CondensationMethod::kThreshold, std::nullopt});
  ASSERT_EQ(seed_default.size(), 1u) << "τ = 0.6 keeps only the 0.8 voxel";
  const auto low = condense(two_blobs(), {CondensationMethod::kThreshold, 0.2});
  ASSERT_EQ(low.size(), 3u);
  EXPECT_DOUBLE_EQ(low[0].mass, 0.8);
  EXPECT_DOUBLE_EQ(low[1].mass, 0.5);
  EXPECT_DOUBLE_EQ(low[2].mass, 0.25);
  EXPECT_TRUE(low[2].has_force);
  EXPECT_FALSE(low[1].has_force);
}

TEST(Condensation, ContactForceIsLikelihoodWeightedAcrossVoxels) {
  HypothesisSpace space(1.0);
  HypothesisCloud c = cloud("ft", 0, {{0.5, 0.5, 0.5, 0.5}, {1.5, 0.5, 0.5, 0.25}});
  c.fx_n = {2.0, 0.0}, c.fy_n = {0.0, 4.0}, c.fz_n = {0.0, 0.0};
  space.add_cloud(c);
  const auto contacts = condense(space, {});
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_TRUE(contacts[0].force_n.isApprox(Eigen::Vector3d(1.0 / 0.75, 1.0 / 0.75, 0.0)));
}

TEST(Condensation, NullAndSupportOnlyVoxelsNeverBecomeContacts) {
  HypothesisSpace space(1.0);
  space.add_cloud(cloud("t", 0, {{0.5, 0.5, 0.5, 0.9}, {1.5, 0.5, 0.5, 0.9}}));
  space.add_cloud(cloud("n", 0, {{0.5, 0.5, 0.5, 0.01}}, HypothesisType::kNull));
  space.add_cloud(cloud("s", 0, {{2.5, 0.5, 0.5, 0.9}, {3.5, 0.5, 0.5, 0.9}}, HypothesisType::kSupport));
  const auto contacts = condense(space, {CondensationMethod::kCluster, std::nullopt});
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_EQ(contacts[0].voxels, 1u) << "the vetoed voxel neither counts nor bridges";
  EXPECT_DOUBLE_EQ(contacts[0].position_m.x(), 1.5);
  EXPECT_EQ(contacts[0].sources, std::vector<std::string>{"t"});
}

TEST(Condensation, EqualMassesAreOrderedBySmallestMortonCode) {
  HypothesisSpace space(1.0);
  space.add_cloud(cloud("t", 0, {{9.5, 0.5, 0.5, 0.5}, {0.5, 0.5, 0.5, 0.5}, {4.5, 0.5, 0.5, 0.5}}));
  const auto contacts = condense(space, {});
  ASSERT_EQ(contacts.size(), 3u);
  EXPECT_DOUBLE_EQ(contacts[0].position_m.x(), 0.5);
  EXPECT_DOUBLE_EQ(contacts[1].position_m.x(), 4.5);
  EXPECT_DOUBLE_EQ(contacts[2].position_m.x(), 9.5);
}

TEST(Condensation, AFrameReportsTheMostMassiveMaxContactsAndCountsTheRest) {
  // Ten isolated voxels (a contact each), masses 0.15 ... 0.6, one with a force.
  HypothesisSpace space(1.0);
  HypothesisCloud c = cloud("a", 0, {});
  for (int i = 0; i < 10; ++i) c.push_back(2.0 * i + 0.5, 0.5, 0.5, 0.15 + 0.05 * i);
  space.add_cloud(c);
  CondensationConfig all{CondensationMethod::kCluster, std::nullopt};
  CondensationWorkspace workspace;
  const std::vector<Contact> every = condense(space, all, workspace);
  ASSERT_EQ(every.size(), 10u);
  EXPECT_EQ(workspace.contacts_dropped(), 0u);
  EXPECT_EQ(all.max_contacts, CondensationConfig::kDefaultMaxContacts);
  CondensationConfig bounded = all;
  bounded.max_contacts = 3;
  const std::vector<Contact> top = condense(space, bounded, workspace);
  ASSERT_EQ(top.size(), 3u);
  EXPECT_EQ(workspace.contacts_dropped(), 7u);
  for (std::size_t i = 0; i < top.size(); ++i) {  // the same contacts as the unbounded call's first three
    EXPECT_EQ(top[i].mass, every[i].mass);
    EXPECT_EQ(top[i].position_m, every[i].position_m);
    EXPECT_EQ(top[i].sources, every[i].sources);
  }
  EXPECT_DOUBLE_EQ(top[0].mass, 0.6) << "the most massive first";
  bounded.max_contacts = 0;
  EXPECT_THROW((void)condense(space, bounded), InputError);
}

TEST(Condensation, RejectsThresholdOutsideUnitInterval) {
  HypothesisSpace space;
  EXPECT_THROW(condense(space, {CondensationMethod::kCluster, 0.0}), InputError);
  EXPECT_THROW(condense(space, {CondensationMethod::kCluster, 1.5}), InputError);
  EXPECT_TRUE(condense(space, {CondensationMethod::kCluster, 1.0}).empty());
}

}  // namespace
}  // namespace contactfuse
