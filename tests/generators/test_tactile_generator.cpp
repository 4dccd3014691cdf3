#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/generators/tactile_generator.hpp"

namespace contactfuse {
namespace {

const std::string kRobot = CONTACTFUSE_DATA_DIR "/robot";

TEST(TactileGenerator, PressedTaxelsGiveTheirWorldPositionsWithTheValueLaw) {
  const RobotModel robot = RobotModel::from_urdf_file(kRobot + "/robot.urdf");
  const SensorModel sensors = SensorModel::from_yaml_file(kRobot + "/sensors.yml", robot);
  TactileGeneratorConfig seed_method;  // single taxels count (the value law on its own)
  seed_method.drop_isolated_taxels = false;
  TactileGenerator tactile(robot, sensors, seed_method);
  const LinkPoses poses = robot.forward_kinematics({{"arm_joint_1", 0.4}, {"finger_2_proximal_joint", 1.0}});
  TactileReading tip{"finger_2_tip", std::vector<double>(24, 0.0)}, palm{"palm", std::vector<double>(64, 0.01)};
  tip.values[2 * 3 + 1] = 8.0;  // taxel (2, 1)
  tip.values[5 * 3 + 0] = 2.0;  // taxel (5, 0)
  palm.values[0] = 4.0;  // taxel (0, 0); the rest is under the noise floor
  const HypothesisCloud cloud = tactile.generate({tip, palm}, poses, 0.5);
  ASSERT_EQ(cloud.size(), 3u);
  EXPECT_EQ(cloud.source, "tactile");
  EXPECT_DOUBLE_EQ(cloud.likelihood[0], 1.0);  // 8 / 8
  EXPECT_DOUBLE_EQ(cloud.likelihood[1], 0.25);  // 2 / 8
  EXPECT_DOUBLE_EQ(cloud.likelihood[2], 0.5);  // 4 / 8: the maximum is the frame's
  const TactilePad& pad = sensors.pads[1];
  ASSERT_EQ(pad.id, "finger_2_tip");
  const Eigen::Vector3d want = poses[static_cast<std::size_t>(pad.link)] * pad.taxel_in_link(2, 1);
  EXPECT_TRUE(Eigen::Vector3d(cloud.x_m[0], cloud.y_m[0], cloud.z_m[0]).isApprox(want, 1e-12));
  // Taxel (2, 1) is 1.5 pitches from the pad centre along the pad's x.
  EXPECT_NEAR((pad.taxel_in_link(2, 1) - pad.origin.translation()).norm(), 1.5 * pad.pitch_m, 1e-12);

  EXPECT_EQ(tactile.generate({{"finger_2_tip", std::vector<double>(24, 0.0)}}, poses, 0.6).size(), 0u);
  EXPECT_THROW(tactile.generate({{"nose", {}}}, poses, 0.7), InputError);
  EXPECT_THROW(tactile.generate({{"finger_2_tip", std::vector<double>(5, 1.0)}}, poses, 0.7), InputError);
  EXPECT_THROW(tactile.generate({{"finger_2_tip", std::vector<double>(24, -1.0)}}, poses, 0.7), InputError);
}

TEST(TactileGenerator, IsolatedTaxelsAreDroppedAndDoNotNormaliseTheOthers) {
  const RobotModel robot = RobotModel::from_urdf_file(kRobot + "/robot.urdf");
  const SensorModel sensors = SensorModel::from_yaml_file(kRobot + "/sensors.yml", robot);
  TactileGenerator tactile(robot, sensors);  // default: isolated taxels dropped
  const LinkPoses poses = robot.forward_kinematics({});
  TactileReading tip{"finger_2_tip", std::vector<double>(24, 0.0)};
  tip.values[0 * 3 + 0] = 9.0;  // a spike alone in a corner
  tip.values[4 * 3 + 1] = 2.0;  // a patch of two diagonal neighbours
  tip.values[5 * 3 + 2] = 1.0;
  const HypothesisCloud cloud = tactile.generate({tip}, poses, 0.1);
  ASSERT_EQ(cloud.size(), 2u) << "the spike is dropped";
  EXPECT_DOUBLE_EQ(cloud.likelihood[0], 1.0) << "2 / 2: the dropped spike is not the maximum";
  EXPECT_DOUBLE_EQ(cloud.likelihood[1], 0.5);
  TactileGeneratorConfig keep;
  keep.drop_isolated_taxels = false;
  EXPECT_EQ(TactileGenerator(robot, sensors, keep).generate({tip}, poses, 0.1).size(), 3u);
}

TEST(TactileGenerator, TheFloorIsEstimatedFromContactFreeFramesSoNoiseIsNoContact) {
  const RobotModel robot = RobotModel::from_urdf_file(kRobot + "/robot.urdf");
  const SensorModel sensors = SensorModel::from_yaml_file(kRobot + "/sensors.yml", robot);
  const LinkPoses poses = robot.forward_kinematics({});
  // A noisy pad: baselines of 0.05–0.12 and ±0.03 of noise (twice the experiment's sensor), far above
  // the fixed floor of 0.05.
  const auto noisy = [](int frame) {
    TactileReading r{"finger_2_tip", std::vector<double>(24, 0.0)};
    for (int i = 0; i < 24; ++i)
      r.values[static_cast<std::size_t>(i)] = 0.05 + 0.003 * i + 0.03 * (((i * 7 + frame * 13) % 5) - 2) / 2.0;
    return r;
  };
  TactileGeneratorConfig fixed;
  fixed.estimate_floor = false;
  TactileGenerator seed_floor(robot, sensors, fixed), estimated(robot, sensors);
  for (int f = 0; f < 6; ++f) {
    (void)seed_floor.generate({noisy(f)}, poses, 0.1 * f);
    (void)estimated.generate({noisy(f)}, poses, 0.1 * f);
  }
  EXPECT_GT(seed_floor.generate({noisy(6)}, poses, 0.6).size(), 10u) << "the fixed floor takes noise for contact";
  EXPECT_EQ(estimated.generate({noisy(6)}, poses, 0.6).size(), 0u) << "the estimated floor does not";
  const auto [floor, frames] = estimated.floor_of("finger_2_tip");
  EXPECT_EQ(frames, 7) << "every frame so far was contact-free";
  EXPECT_GT(floor, 0.05);
  EXPECT_LT(floor, 0.25) << "5 sigma of a noise of about 0.02";
  // A press of 0.6 over four taxels stands out; its likelihood is its excess over the baseline.
  TactileReading press = noisy(7);
  for (const int i : {7, 8, 10, 11}) press.values[static_cast<std::size_t>(i)] += 0.6;
  const HypothesisCloud cloud = estimated.generate({press}, poses, 0.7);
  EXPECT_EQ(cloud.size(), 4u);
  EXPECT_EQ(estimated.floor_of("finger_2_tip").second, 7) << "a loaded frame does not enter the estimate";
  // Before floor_min_frames contact-free frames only a load counts (tare_max): noise makes nothing.
  TactileGenerator fresh(robot, sensors);
  EXPECT_EQ(fresh.floor_of("finger_2_tip"), (std::pair<double, int>{0.25, 0}));
  EXPECT_EQ(fresh.generate({noisy(0)}, poses, 0.0).size(), 0u) << "a first noisy frame is no contact";
  TactileReading loaded = noisy(1);
  for (const int i : {7, 8, 10, 11}) loaded.values[static_cast<std::size_t>(i)] += 0.6;
  EXPECT_EQ(fresh.generate({loaded}, poses, 0.1).size(), 4u) << "a press is seen from the first frames";
  TactileGeneratorConfig bad;
  bad.floor_sigmas = 0;
  EXPECT_THROW(TactileGenerator(robot, sensors, bad), InputError);
  bad = {};
  bad.floor_window_frames = 1, bad.floor_min_frames = 2;
  EXPECT_THROW(TactileGenerator(robot, sensors, bad), InputError);
}

TEST(TactileGenerator, PadGridsAreBoundedWhenTheSensorModelIsRead) {
  // rows · cols was an int: 65536 × 65536 overflowed (to 0 in practice, so that a record with no
  // values was a whole frame of this pad).
  const RobotModel robot = RobotModel::from_urdf_file(kRobot + "/robot.urdf");
  const auto path = (std::filesystem::temp_directory_path() / "contactfuse_test_pad_limits.yml").string();
  const auto error_for = [&](int rows, int cols) {
    std::ofstream(path) << "tactile_pads:\n  - {id: big, link: palm_link, rows: " << rows << ", cols: " << cols
                        << ", pitch: 0.001}\n";
    try {
      (void)SensorModel::from_yaml_file(path, robot);
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string("(loaded)");
  };
  EXPECT_EQ(error_for(65536, 65536),
            path +
                ":2: tactile pad 'big': 65536 x 65536 taxels is too many; rows and cols must be at most "
                "4096 and rows x cols at most 1048576");
  EXPECT_NE(error_for(4097, 1).find("4097 x 1 taxels is too many"), std::string::npos);
  EXPECT_NE(error_for(2048, 1024).find("2048 x 1024 taxels is too many"), std::string::npos)
      << "each side fits, the product does not";
  EXPECT_EQ(error_for(4096, 256), "(loaded)") << "2^20 taxels is the limit";
  EXPECT_EQ(error_for(1, 4096), "(loaded)");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace contactfuse
