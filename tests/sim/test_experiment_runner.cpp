// The experiment end to end on a small run: logs that `run` reads, a table, and the same results for
// one and two threads.
#include <atomic>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "contactfuse/sim/experiment_runner.hpp"
#include "test_util.hpp"

namespace contactfuse {
namespace {

TEST(ExperimentRunner, ASmallRunGivesTheSameResultsForOneAndTwoThreads) {
  const RobotDescription model = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const std::vector<ExperimentObject> objects = {{"box", CONTACTFUSE_DATA_DIR "/objects/box.obj"}};
  ExperimentConfig config;
  const auto touches = static_cast<std::size_t>(test::sized(2, 1));
  config.touches_per_object = static_cast<int>(touches);
  config.configurations = {{"Force", {"force_torque"}}, {"All+Simulator", {"force_torque", "simulator"}}};
  config.threads = 1;
  const ExperimentResult one = run_experiment(model, objects, config);
  config.threads = 2;
  std::atomic<std::size_t> calls{0};
  const ExperimentResult two = run_experiment(model, objects, config, [&](std::size_t, std::size_t total) {
    EXPECT_EQ(total, touches);
    ++calls;  // from either worker
  });
  EXPECT_EQ(calls.load(), touches);
  ASSERT_EQ(one.table.size(), 2u);
  ASSERT_EQ(one.logs.size(), touches);
  for (std::size_t i = 0; i < one.logs.size(); ++i) EXPECT_EQ(one.logs[i].log, two.logs[i].log) << "touch " << i;
  for (std::size_t r = 0; r < 2; ++r) {
    EXPECT_EQ(one.table[r].detected, two.table[r].detected);
    EXPECT_EQ(one.table[r].total, two.table[r].total);
    EXPECT_EQ(one.table[r].epsilon_cm, two.table[r].epsilon_cm);
    EXPECT_EQ(one.table[r].false_contacts, two.table[r].false_contacts);
    EXPECT_EQ(one.table[r].persistence, two.table[r].persistence);
    EXPECT_EQ(one.table[r].latency_s, two.table[r].latency_s);
    EXPECT_EQ(one.table[r].touches_detected, two.table[r].touches_detected);
    EXPECT_GE(one.table[r].total, touches) << "every touch has at least one true contact";
  }
  EXPECT_EQ(one.generator_failures, 0u);
  EXPECT_GT(one.table[0].detected_any_frame, 0u) << "the wrist sensor sees a push of a few newtons";
  // The logs are sensor logs of docs/sensor_log.md: joints, wrench and object pose every frame.
  EXPECT_NE(one.logs[0].log.find("\"type\": \"wrench\""), std::string::npos);
  EXPECT_NE(one.logs[0].log.find("\"type\": \"object_pose\""), std::string::npos);
  // The table's rows: the seed's five by this project's methods, then others; every "(seed)" row uses
  // the seed's methods, and names are unique.
  const auto rows = seed_configurations();
  ASSERT_GT(rows.size(), 5u);
  const std::vector<std::string> five{"Tactile", "Force", "Range", "All", "All+Simulator"};
  std::set<std::string> names;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (r < 5) {
      EXPECT_EQ(rows[r].name, five[r]);
    }
    EXPECT_EQ(rows[r].seed_method, rows[r].name.find("(seed)") != std::string::npos) << rows[r].name;
    EXPECT_TRUE(names.insert(rows[r].name).second) << rows[r].name;
  }
  ExperimentConfig bad_pose = config;
  bad_pose.pose_error_m = -0.01;
  EXPECT_THROW(bad_pose.validate(), InputError);
  bad_pose.pose_error_m = std::nan("");
  EXPECT_THROW(bad_pose.validate(), InputError);
  GeneratorSetConfig seed;
  use_seed_method(seed);
  EXPECT_FALSE(seed.force_torque.config.push_only);
  EXPECT_EQ(seed.range.config.motion_reference, MotionReference::kPrevious);
  EXPECT_FALSE(seed.range.config.ogm_follows_object);
  EXPECT_EQ(seed.range.config.share_lambda_m, 0.0);
  EXPECT_FALSE(seed.motion.config.leading_only);
  EXPECT_NE(seed.range.config, GeneratorSetConfig{}.range.config) << "the defaults depart from the seed";
  EXPECT_NE(
      std::find_if(rows.begin(), rows.end(), [](const ExperimentConfiguration& c) { return c.name == "Range (seed)"; }),
      rows.end());
  // The model errors change what the robot reads, never the truth.
  ExperimentConfig exact = config;
  // The same real robot (its surface's error drawn alike), exact sensing: joint offsets, camera
  // extrinsics and latency, inertia off.
  exact.errors = {0.0, 0.0, 0.0, config.errors.sphere_model_m, false, 0.0};
  const ExperimentResult e = run_experiment(model, objects, exact);
  ASSERT_EQ(e.logs.size(), one.logs.size());
  EXPECT_NE(e.logs[0].log, one.logs[0].log) << "joint offsets and the camera's extrinsic error are in the readings";
  ASSERT_EQ(e.logs[0].truth.size(), one.logs[0].truth.size());
  for (std::size_t k = 0; k < e.logs[0].truth.size(); ++k) {
    ASSERT_EQ(e.logs[0].truth[k].contacts.size(), one.logs[0].truth[k].contacts.size());
    for (std::size_t c = 0; c < e.logs[0].truth[k].contacts.size(); ++c)
      EXPECT_EQ(e.logs[0].truth[k].contacts[c].position_m, one.logs[0].truth[k].contacts[c].position_m);
  }
  // The real surface off the sphere model moves the truth, by millimetres.
  ExperimentConfig nominal = exact;
  nominal.errors.sphere_model_m = 0.0;
  const ExperimentResult n = run_experiment(model, objects, nominal);
  ASSERT_FALSE(n.logs[0].truth.empty());
  const auto& a = n.logs[0].truth.back().contacts;
  const auto& b = e.logs[0].truth.back().contacts;
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_GT((a[0].position_m - b[0].position_m).norm(), 1e-5);
  EXPECT_LT((a[0].position_m - b[0].position_m).norm(), 0.02);
  ExperimentConfig bad_errors = config;
  bad_errors.errors.joint_offset_rad = -1e-3;
  EXPECT_THROW(bad_errors.validate(), InputError);
  bad_errors = config;
  bad_errors.plan.friction_coefficient = std::nan("");
  EXPECT_THROW(bad_errors.validate(), InputError);
  config.configurations = {{"Nothing", {"no_such_generator"}}};
  EXPECT_THROW((void)run_experiment(model, objects, config), InputError);
}

}  // namespace
}  // namespace contactfuse
