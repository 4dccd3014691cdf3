// Fusion semantics v2 (docs/formats.md, "Fusion semantics"): one test per rule that v2 changed, on the
// hypothesis space and through the integrator.
#include <gtest/gtest.h>

#include "contactfuse/core/integrator.hpp"
#include "test_util.hpp"

namespace contactfuse {
namespace {

using test::cloud;
constexpr auto kNull = HypothesisType::kNull;
constexpr auto kSupport = HypothesisType::kSupport;

TEST(FusionRules, NullThenRegularIsNotStored) {
  HypothesisSpace space;
  space.add_cloud(cloud("free", 0.0, {{0, 0, 0, 0.2}}, kNull));
  space.add_cloud(cloud("tactile", 0.1, {{0, 0, 0, 0.9}, {1, 0, 0, 0.9}}));
  space.add_cloud(cloud("sim", 0.1, {{0, 0, 0, 0.9}}, kSupport));
  const auto vetoed = space.voxel_at({0, 0, 0});
  ASSERT_TRUE(vetoed);
  ASSERT_EQ(vetoed->entries.size(), 1u) << "regular and support arriving on a null are not stored";
  EXPECT_EQ(vetoed->entries[0].source, "free");
  EXPECT_DOUBLE_EQ(vetoed->fused_likelihood, 0.2);
  EXPECT_FALSE(vetoed->candidate);
  const auto elsewhere = space.voxel_at({1, 0, 0});
  ASSERT_TRUE(elsewhere) << "the same cloud's other voxels are stored";
  EXPECT_TRUE(elsewhere->candidate);
  EXPECT_EQ(space.entry_count(), 2u);
  EXPECT_EQ(space.voxel_count(), 2u);
}

TEST(FusionRules, RegularThenNullDeletesTheOtherEntries) {
  HypothesisSpace space;
  space.add_cloud(cloud("tactile", 0.0, {{0, 0, 0, 0.9}, {1, 0, 0, 0.9}}));
  space.add_cloud(cloud("sim", 0.0, {{0, 0, 0, 0.5}}, kSupport));
  space.add_cloud(cloud("walls", 0.0, {{0, 0, 0, 0.1}}, kNull));
  space.add_cloud(cloud("free", 0.1, {{0, 0, 0, 0.3}}, kNull));
  const auto v = space.voxel_at({0, 0, 0});
  ASSERT_TRUE(v);
  ASSERT_EQ(v->entries.size(), 1u) << "every other entry is deleted, another source's null included";
  EXPECT_EQ(v->entries[0].source, "free");
  EXPECT_DOUBLE_EQ(v->fused_likelihood, 0.3);
  EXPECT_EQ(space.entry_count(), 2u);
  EXPECT_TRUE(space.voxel_at({1, 0, 0})) << "the null's voxels only";
}

TEST(FusionRules, ASourcesOwnEntryIsReplacedBeforeTheNullRuleApplies) {
  HypothesisSpace space;
  space.add_cloud(cloud("camera", 0.0, {{0, 0, 0, 0.4}}, kNull));
  space.add_cloud(cloud("camera", 0.1, {{0, 0, 0, 0.6}}));
  auto v = space.voxel_at({0, 0, 0});
  ASSERT_TRUE(v);
  ASSERT_EQ(v->entries.size(), 1u);
  EXPECT_EQ(v->entries[0].type, HypothesisType::kRegular) << "its own null does not discard it";
  EXPECT_TRUE(v->candidate);
  // A null and an own older null: the regular is replaced by nothing when another null is present.
  space.add_cloud(cloud("free", 0.2, {{0, 0, 0, 0.1}}, kNull));
  space.add_cloud(cloud("camera", 0.3, {{0, 0, 0, 0.6}}));
  v = space.voxel_at({0, 0, 0});
  ASSERT_TRUE(v);
  ASSERT_EQ(v->entries.size(), 1u);
  EXPECT_EQ(v->entries[0].source, "free");
}

TEST(FusionRules, AnExpiredNullNoLongerDiscardsAndWhatItDeletedStaysGone) {
  IntegratorConfig config;
  config.timeout_s = 0.5;
  Integrator integrator(config);
  integrator.declare_sources({"tactile"});
  ASSERT_TRUE(integrator.add_cloud(cloud("tactile", 0.0, {{0, 0, 0, 0.9}})));
  EXPECT_FALSE(integrator.add_cloud(cloud("free", 0.1, {{0, 0, 0, 0.5}}, kNull))) << "tactile has not reported since";
  EXPECT_EQ(integrator.space().entry_count(), 1u) << "the null deleted the regular entry";
  // At t = 0.7 the null (t = 0.1) has expired: expiry runs before the cloud is added.
  const auto frame = integrator.add_cloud(cloud("tactile", 0.7, {{1, 0, 0, 0.9}}));
  ASSERT_TRUE(frame);
  ASSERT_EQ(frame->contacts.size(), 1u) << "nothing comes back where the null was";
  EXPECT_NEAR(frame->contacts[0].position_m.x(), 1.0025, 1e-12);
  EXPECT_FALSE(integrator.add_cloud(cloud("tactile", 0.8, {{0, 0, 0, 0.9}}))) << "free has not reported since";
  EXPECT_EQ(integrator.take_frame().contacts.size(), 2u) << "a regular entry where an expired null was is stored";
}

TEST(FusionRules, ExpiryBeforeEachCloudBoundsTheSpaceWhenFramesNeverCome) {
  IntegratorConfig config;
  config.timeout_s = 0.1;
  Integrator integrator(config);
  integrator.declare_sources({"a", "silent"});
  for (int i = 0; i < 3000; ++i) {
    HypothesisCloud c;
    c.source = "a";
    c.t_s = 0.01 * i;
    for (int k = 0; k < 10; ++k) c.push_back(0.01 * i, 0.005 * k, 0.0, 0.5);  // new voxels every time
    ASSERT_FALSE(integrator.add_cloud(c)) << "'silent' never reports";
  }
  // Alive: the clouds of the last 0.1 s (11 of them), 10 voxels each.
  EXPECT_LE(integrator.space().voxel_count(), 110u);
  EXPECT_GE(integrator.space().voxel_count(), 100u);
  EXPECT_EQ(integrator.space().entry_count(), integrator.space().voxel_count());
}

TEST(FusionRules, DetachRemovesAllOfTheSourcesEntriesAtOnce) {
  Integrator integrator;
  integrator.declare_sources({"a", "b"});
  EXPECT_FALSE(integrator.add_cloud(cloud("b", 0.0, {{0, 0, 0, 0.9}, {1, 0, 0, 0.9}})));
  EXPECT_TRUE(integrator.add_cloud(cloud("a", 0.0, {{0, 0, 0, 0.5}})));
  EXPECT_EQ(integrator.space().entry_count(), 3u);
  integrator.detach("b", 0.1);
  EXPECT_EQ(integrator.space().entry_count(), 1u);
  EXPECT_EQ(integrator.space().voxel_count(), 1u);
  const Frame frame = integrator.take_frame();
  ASSERT_EQ(frame.contacts.size(), 1u);
  EXPECT_DOUBLE_EQ(frame.contacts[0].likelihood, 0.5) << "b's entry no longer fuses";
  EXPECT_EQ(frame.contacts[0].sources, std::vector<std::string>{"a"});
}

TEST(FusionRules, ReplaceMakesTheNewestCloudTheSourcesWholeBelief) {
  for (const bool replace : {false, true}) {
    Integrator integrator;
    EXPECT_TRUE(integrator.add_cloud(cloud("other", 0.0, {{0, 0, 0, 0.3}})));
    (void)integrator.add_cloud(cloud("ft", 0.0, {{0, 0, 0, 0.5}, {1, 0, 0, 0.5}}));  // no frame: ft joined
    auto next = cloud("ft", 0.1, {{2, 0, 0, 1.0}});
    next.replace = replace;
    (void)integrator.add_cloud(next);
    const Frame frame = integrator.take_frame();
    if (replace) {
      ASSERT_EQ(frame.contacts.size(), 2u) << "ft's earlier voxels are gone; other's entry stays";
      EXPECT_EQ(integrator.space().entry_count(), 2u);
      EXPECT_EQ(frame.contacts[0].sources, std::vector<std::string>{"ft"});
      EXPECT_EQ(frame.contacts[1].sources, std::vector<std::string>{"other"});
      EXPECT_DOUBLE_EQ(frame.contacts[1].likelihood, 0.3);
    } else {
      EXPECT_EQ(frame.contacts.size(), 3u) << "without replace, earlier voxels stay until they expire";
      EXPECT_EQ(integrator.space().entry_count(), 4u);
    }
  }
}

TEST(FusionRules, ALikelihoodOfExactlyTauPasses) {
  for (const auto method :
       {CondensationMethod::kCluster, CondensationMethod::kCentroid, CondensationMethod::kThreshold}) {
    for (const double tau : {0.1, 0.3, 0.6, 0.7, 1.0}) {
      IntegratorConfig config;
      config.condensation.method = method;
      config.condensation.threshold = tau;
      Integrator integrator(config);
      const auto at = integrator.add_cloud(cloud("a", 0.0, {{0, 0, 0, tau}, {1, 0, 0, tau - 1e-9}}));
      ASSERT_TRUE(at);
      ASSERT_EQ(at->contacts.size(), 1u) << to_string(method) << " tau " << tau << ": p = tau passes, below fails";
      EXPECT_NEAR(at->contacts[0].position_m.x(), 0.0025, 1e-12);
    }
  }
}

TEST(FusionRules, ARejectedCloudExpiresNothing) {
  IntegratorConfig config;
  config.timeout_s = 0.5;
  Integrator integrator(config);
  ASSERT_TRUE(integrator.add_cloud(cloud("a", 0.0, {{0, 0, 0, 0.5}})));
  EXPECT_THROW(integrator.add_cloud(cloud("a", 5.0, {{0, 0, 0, 1.5}})), InputError);
  EXPECT_EQ(integrator.space().entry_count(), 1u);
  EXPECT_DOUBLE_EQ(integrator.now_s(), 0.0);
}

}  // namespace
}  // namespace contactfuse
