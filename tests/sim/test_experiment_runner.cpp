// The experiment end to end on a small run: logs that `run` reads, a table, and the same results for
// one and two threads.
#include <atomic>

#include <gtest/gtest.h>

#include "contactfuse/sim/experiment_runner.hpp"

namespace contactfuse {
namespace {

TEST(ExperimentRunner, ASmallRunGivesTheSameResultsForOneAndTwoThreads) {
  const RobotDescription model = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const std::vector<ExperimentObject> objects = {{"box", CONTACTFUSE_DATA_DIR "/objects/box.obj"}};
  ExperimentConfig config;
  config.touches_per_object = 2;
  config.configurations = {{"Force", {"force_torque"}}, {"All+Simulator", {"force_torque", "simulator"}}};
  config.threads = 1;
  const ExperimentResult one = run_experiment(model, objects, config);
  config.threads = 2;
  std::atomic<std::size_t> calls{0};
  const ExperimentResult two = run_experiment(model, objects, config, [&](std::size_t, std::size_t total) {
    EXPECT_EQ(total, 2u);
    ++calls;  // from either worker
  });
  EXPECT_EQ(calls.load(), 2u);
  ASSERT_EQ(one.table.size(), 2u);
  ASSERT_EQ(one.logs.size(), 2u);
  for (std::size_t i = 0; i < one.logs.size(); ++i) EXPECT_EQ(one.logs[i].log, two.logs[i].log) << "touch " << i;
  for (std::size_t r = 0; r < 2; ++r) {
    EXPECT_EQ(one.table[r].detected, two.table[r].detected);
    EXPECT_EQ(one.table[r].total, two.table[r].total);
    EXPECT_EQ(one.table[r].epsilon_cm, two.table[r].epsilon_cm);
    EXPECT_EQ(one.table[r].false_contacts, two.table[r].false_contacts);
    EXPECT_GE(one.table[r].total, 2u) << "every touch has at least one true contact";
  }
  EXPECT_EQ(one.generator_failures, 0u);
  EXPECT_GT(one.table[0].detected, 0u) << "the wrist sensor sees a push of a few newtons";
  // The logs are sensor logs of docs/sensor_log.md: joints, wrench and object pose every frame.
  EXPECT_NE(one.logs[0].log.find("\"type\": \"wrench\""), std::string::npos);
  EXPECT_NE(one.logs[0].log.find("\"type\": \"object_pose\""), std::string::npos);
  // The table's rows: the seed's five, then three by the seed's own methods.
  const auto rows = seed_configurations();
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[0].name, "Tactile");
  EXPECT_EQ(rows[4].name, "All+Simulator");
  EXPECT_FALSE(rows[4].seed_method);
  EXPECT_TRUE(rows[5].seed_method && rows[6].seed_method && rows[7].seed_method);
  EXPECT_EQ(rows[6].name, "Range (seed)");
  EXPECT_EQ(rows[6].generators, std::vector<std::string>{"range"});
  GeneratorSetConfig seed;
  use_seed_method(seed);
  EXPECT_FALSE(seed.force_torque.config.push_only);
  EXPECT_EQ(seed.range.config.motion_reference, MotionReference::kPrevious);
  EXPECT_FALSE(seed.range.config.ogm_follows_object);
  EXPECT_EQ(seed.range.config.share_lambda_m, 0.0);
  EXPECT_NE(seed.range.config, GeneratorSetConfig{}.range.config) << "the defaults depart from the seed";
  config.configurations = {{"Nothing", {"no_such_generator"}}};
  EXPECT_THROW((void)run_experiment(model, objects, config), InputError);
}

}  // namespace
}  // namespace contactfuse
