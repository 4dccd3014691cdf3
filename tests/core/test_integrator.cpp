#include <gtest/gtest.h>

#include "contactfuse/core/integrator.hpp"
#include "test_util.hpp"

namespace contactfuse {
namespace {

using test::cloud;

TEST(Integrator, SourcesBecomeActiveWithTheirFirstCloud) {
  // Rule 9 without a header.
  Integrator integrator;
  const auto first = integrator.add_cloud(cloud("a", 0.1, {{0, 0, 0, 0.5}}));
  ASSERT_TRUE(first) << "a is the only active source";
  EXPECT_DOUBLE_EQ(first->t_s, 0.1);
  ASSERT_EQ(first->contacts.size(), 1u);
  EXPECT_FALSE(integrator.add_cloud(cloud("b", 0.2, {{0, 0, 0, 0.5}}))) << "a has not reported since";
  const auto second = integrator.add_cloud(cloud("a", 0.3, {{0, 0, 0, 0.5}}));
  ASSERT_TRUE(second);
  EXPECT_DOUBLE_EQ(second->t_s, 0.3);
  EXPECT_DOUBLE_EQ(second->contacts.at(0).likelihood, 0.75);
  EXPECT_EQ(integrator.active_sources(), (std::vector<std::string>{"a", "b"}));
}

TEST(Integrator, HeaderMakesFramesWaitAndTheFasterSourcesNewestCloudWins) {
  Integrator integrator;
  integrator.declare_sources({"slow", "fast"});
  EXPECT_FALSE(integrator.add_cloud(cloud("fast", 0.00, {{0, 0, 0, 0.9}})));
  EXPECT_FALSE(integrator.add_cloud(cloud("fast", 0.01, {{0, 0, 0, 0.2}})));
  const auto frame = integrator.add_cloud(cloud("slow", 0.02, {{0, 0, 0, 0.5}}));
  ASSERT_TRUE(frame);
  EXPECT_DOUBLE_EQ(frame->t_s, 0.02);
  EXPECT_NEAR(frame->contacts.at(0).likelihood, 1 - 0.8 * 0.5, 1e-15);
  EXPECT_FALSE(integrator.add_cloud(cloud("slow", 0.03, {{0, 0, 0, 0.5}}))) << "deliveries reset after a frame";
}

TEST(Integrator, DetachStopsWaitingAndANewCloudReattaches) {
  Integrator integrator;
  integrator.declare_sources({"a", "b"});
  EXPECT_FALSE(integrator.add_cloud(cloud("a", 0.0, {{0, 0, 0, 0.5}})));
  integrator.detach("b", 0.05);
  EXPECT_EQ(integrator.active_sources(), std::vector<std::string>{"a"});
  EXPECT_TRUE(integrator.add_cloud(cloud("a", 0.1, {{0, 0, 0, 0.5}})));
  EXPECT_THROW(integrator.detach("b", 0.2), InputError) << "b is not active any more";
  EXPECT_THROW(integrator.detach("nobody", 0.2), InputError);
  EXPECT_FALSE(integrator.add_cloud(cloud("b", 0.2, {{0, 0, 0, 0.5}}))) << "b is back, a has not reported";
  EXPECT_TRUE(integrator.add_cloud(cloud("a", 0.3, {{0, 0, 0, 0.5}})));
}

TEST(Integrator, TimeGoingBackwardsIsRejectedWithoutSideEffects) {
  Integrator integrator;
  ASSERT_TRUE(integrator.add_cloud(cloud("a", 1.0, {{0, 0, 0, 0.5}})));
  EXPECT_THROW(integrator.add_cloud(cloud("a", 0.5, {{1, 0, 0, 0.5}})), InputError);
  EXPECT_THROW(integrator.add_cloud(cloud("b", 0.5, {{1, 0, 0, 0.5}})), InputError);
  EXPECT_THROW(integrator.detach("a", 0.5), InputError);
  EXPECT_DOUBLE_EQ(integrator.now_s(), 1.0);
  EXPECT_EQ(integrator.space().voxel_count(), 1u);
  EXPECT_EQ(integrator.active_sources(), std::vector<std::string>{"a"});
  EXPECT_TRUE(integrator.add_cloud(cloud("a", 1.0, {{0, 0, 0, 0.5}}))) << "equal time is allowed";
}

TEST(Integrator, FramesExpireEntriesOlderThanTheTimeout) {
  IntegratorConfig config;
  config.timeout_s = 0.5;
  Integrator integrator(config);
  ASSERT_TRUE(integrator.add_cloud(cloud("a", 0.0, {{0, 0, 0, 0.5}})));
  const auto at_timeout = integrator.add_cloud(cloud("a", 0.5, {{1, 0, 0, 0.5}}));
  ASSERT_TRUE(at_timeout);
  EXPECT_EQ(at_timeout->contacts.size(), 2u) << "now − t = timeout is still alive";
  const auto later = integrator.add_cloud(cloud("a", 0.6, {{1, 0, 0, 0.5}}));
  ASSERT_TRUE(later);
  ASSERT_EQ(later->contacts.size(), 1u);
  EXPECT_NEAR(later->contacts[0].position_m.x(), 1.0025, 1e-12);
}

// A sensor sweeping new ground near the voxel limit: what it saw a second ago has expired by the time
// of its next cloud, so the limit, counted after that cloud's own expiry, never stops the stream.
TEST(Integrator, ASweepingSensorAtTheVoxelLimitKeepsFusing) {
  IntegratorConfig config;
  config.voxel_size_m = 0.01;
  config.timeout_s = 0.5;
  config.limits.max_voxels = 100;
  Integrator integrator(config);
  for (int k = 0; k < 6; ++k) {
    HypothesisCloud c;
    c.source = "camera";
    c.t_s = k;
    for (int i = 0; i < 60; ++i) c.push_back(0.01 * (100 * k + 2 * i + 0.5), 0.005, 0.005, 0.5);  // 60 isolated voxels
    const auto frame = integrator.add_cloud(c);
    ASSERT_TRUE(frame) << "cloud " << k;
    EXPECT_EQ(frame->contacts.size(), 60u) << "cloud " << k << ": only its own voxels are left";
  }
  HypothesisCloud wide;
  wide.source = "camera";
  wide.t_s = 6.0;
  for (int i = 0; i < 101; ++i) wide.push_back(0.01 * (2000 + 2 * i + 0.5), 0.005, 0.005, 0.5);
  EXPECT_THROW((void)integrator.add_cloud(wide), InputError) << "101 voxels at once still pass the limit";
  EXPECT_EQ(integrator.space().voxel_count(), 60u);
  EXPECT_DOUBLE_EQ(integrator.now_s(), 5.0) << "a refused cloud does not move time on";
}

TEST(Integrator, RejectsBadConfiguration) {
  IntegratorConfig config;
  config.voxel_size_m = -1;
  EXPECT_THROW(Integrator{config}, InputError);
  config = {};
  config.timeout_s = std::nan("");
  EXPECT_THROW(Integrator{config}, InputError);
  config = {};
  config.threads = -2;
  EXPECT_THROW(Integrator{config}, InputError);
  config = {};
  config.condensation.threshold = 0.0;
  EXPECT_THROW(Integrator{config}, InputError);
  Integrator ok;
  EXPECT_THROW(ok.declare_sources({"a", ""}), InputError);
  EXPECT_TRUE(ok.active_sources().empty()) << "a rejected header declares nothing";
}

}  // namespace
}  // namespace contactfuse
