#include <bit>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/generators/surface_generators.hpp"
#include "generators/surface_sampler.hpp"
#include "geometry/spheres.hpp"

namespace contactfuse {
namespace {

const std::string kRobot = CONTACTFUSE_DATA_DIR "/robot";

RobotModel shipped() {
  RobotModel robot = RobotModel::from_urdf_file(kRobot + "/robot.urdf");
  robot.load_sphere_yaml(kRobot + "/spheres.yml");
  return robot;
}

/// Largest |signed distance| of the cloud's points to the spheres of `links` at joint values q.
double off_surface(const RobotModel& robot, const JointValues& q, const std::vector<std::string>& links,
                   const HypothesisCloud& c) {
  SphereCloud s;
  robot.spheres_in_root(robot.forward_kinematics(q), links, s);
  std::vector<double> d(c.size());
  kernels::signed_distance_to_spheres({s.cx, s.cy, s.cz, s.r}, {c.x_m, c.y_m, c.z_m}, d);
  double worst = 0;
  for (const double v : d) worst = std::max(worst, std::abs(v));
  return worst;
}

/// The motion generator's defaults (source "motion", likelihood 0.3) at 4 mm spacing on the given links.
MotionEstimationConfig motion_config(const std::vector<std::string>& links) {
  MotionEstimationConfig config;
  config.spacing_m = 0.004;
  config.links = links;
  return config;
}

TEST(MotionEstimationGenerator, PredictsOneStepAheadOnTheHandSurface) {
  const RobotModel robot = shipped();
  const std::vector<std::string> hand{"palm_link", "finger_1_proximal", "finger_1_distal"};
  MotionEstimationConfig seed = motion_config(hand);
  seed.leading_only = false;  // the seed's method: the whole predicted surface
  MotionEstimationGenerator motion(robot, seed);
  EXPECT_EQ(motion.generate({{"arm_joint_1", 0.0}}, 0.0).size(), 0u) << "needs two states";
  const HypothesisCloud cloud = motion.generate({{"arm_joint_1", 0.1}, {"arm_joint_2", 0.3}}, 0.1);
  ASSERT_GT(cloud.size(), 100u);
  EXPECT_EQ(cloud.type, HypothesisType::kSupport);
  EXPECT_DOUBLE_EQ(cloud.likelihood[0], 0.3);
  // Eq. 4.13: arm_joint_1 0 → 0.1 predicts 0.2; arm_joint_2 had no previous value and stays.
  EXPECT_LT(off_surface(robot, {{"arm_joint_1", 0.2}, {"arm_joint_2", 0.3}}, hand, cloud), 1e-9);
  EXPECT_GT(off_surface(robot, {{"arm_joint_1", 0.1}, {"arm_joint_2", 0.3}}, hand, cloud), 0.01)
      << "not the current pose";
}

TEST(MotionEstimationGenerator, LeadingSurfaceOnlyIsTheSideMovingAhead) {
  const RobotModel robot = shipped();
  const std::vector<std::string> hand{"palm_link", "finger_1_proximal", "finger_1_distal"};
  MotionEstimationConfig whole_config = motion_config(hand);
  whole_config.leading_only = false;
  MotionEstimationGenerator leading(robot, motion_config(hand)), whole(robot, whole_config);
  const JointValues q0{{"arm_joint_1", 0.0}, {"arm_joint_2", 0.5}}, q1{{"arm_joint_1", 0.02}, {"arm_joint_2", 0.5}};
  (void)leading.generate(q0, 0.0), (void)whole.generate(q0, 0.0);
  const HypothesisCloud ahead = leading.generate(q1, 0.1), all = whole.generate(q1, 0.1);
  ASSERT_GT(ahead.size(), 10u);
  EXPECT_LT(ahead.size(), all.size() * 3 / 4) << "only part of the surface leads";
  EXPECT_EQ(ahead.type, HypothesisType::kSupport);
  const JointValues predicted{{"arm_joint_1", 0.04}, {"arm_joint_2", 0.5}};
  EXPECT_LT(off_surface(robot, predicted, hand, ahead), 1e-9) << "on the predicted surface";
  // The leading points lie ahead of the whole surface's centre, along the palm's motion.
  const int palm = robot.link_index("palm_link");
  const Eigen::Vector3d motion = robot.forward_kinematics(predicted)[static_cast<std::size_t>(palm)].translation() -
                                 robot.forward_kinematics(q1)[static_cast<std::size_t>(palm)].translation();
  const auto centre = [](const HypothesisCloud& c) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < c.size(); ++i) m += Eigen::Vector3d(c.x_m[i], c.y_m[i], c.z_m[i]);
    return Eigen::Vector3d(m / static_cast<double>(c.size()));
  };
  EXPECT_GT((centre(ahead) - centre(all)).dot(motion.normalized()), 0.005);
  // A still hand predicts no new contact; the seed's method still covers the whole hand.
  EXPECT_EQ(leading.generate(q1, 0.2).size(), 0u);
  EXPECT_EQ(whole.generate(q1, 0.2).size(), all.size());
  MotionEstimationConfig strict = motion_config(hand);
  strict.min_advance_m = 1.0;
  MotionEstimationGenerator slow(robot, strict);
  (void)slow.generate(q0, 0.0);
  EXPECT_EQ(slow.generate(q1, 0.1).size(), 0u) << "an advance under min_advance_m is noise";
  MotionEstimationConfig held_config = motion_config(hand);
  held_config.held_joints = {"arm_joint_1"};  // as a compliant joint: moved by a push, not extrapolated
  MotionEstimationGenerator held(robot, held_config);
  (void)held.generate(q0, 0.0);
  EXPECT_EQ(held.generate(q1, 0.1).size(), 0u);
}

/// The leading surface as a scan of every sphere finds it (the serial reference of the generator's
/// pruned search): for each predicted sample, the sphere whose surface is nearest (first on a tie),
/// its outward normal and the same body point's motion.
HypothesisCloud leading_by_full_scan(const RobotModel& robot, const MotionEstimationConfig& config,
                                     const JointValues& q0, const JointValues& q1) {
  JointValues predicted = q1;
  for (auto& [name, value] : predicted) value += value - q0.at(name);
  const LinkPoses now = robot.forward_kinematics(q1), next = robot.forward_kinematics(predicted);
  std::vector<int> links;
  for (const std::string& l : config.links) links.push_back(robot.link_index(l));
  const SurfaceSampler sampler(robot, links, config.spacing_m);
  std::vector<double> x, y, z;
  sampler.sample(next, {}, x, y, z);
  SphereCloud spheres;
  robot.spheres_in_root(next, config.links, spheres);
  HypothesisCloud cloud;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Eigen::Vector3d p(x[i], y[i], z[i]);
    std::size_t best = 0;
    double best_gap = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < spheres.size(); ++j) {
      const double gap =
          std::abs((p - Eigen::Vector3d(spheres.cx[j], spheres.cy[j], spheres.cz[j])).norm() - spheres.r[j]);
      if (gap < best_gap) best_gap = gap, best = j;
    }
    const Eigen::Vector3d c(spheres.cx[best], spheres.cy[best], spheres.cz[best]);
    const auto link = static_cast<std::size_t>(spheres.link[best]);
    const Eigen::Vector3d before = now[link] * (next[link].inverse() * p);
    if ((p - before).dot((p - c) / (p - c).norm()) >= config.min_advance_m) cloud.push_back(p.x(), p.y(), p.z(), 0.3);
  }
  return cloud;
}

TEST(MotionEstimationGenerator, TheLeadingSurfaceIsTheFullScansBitForBit) {
  const RobotModel robot = shipped();
  const MotionEstimationConfig config =
      motion_config({"palm_link", "finger_1_proximal", "finger_1_distal", "finger_2_proximal", "finger_2_distal",
                     "finger_3_proximal", "finger_3_distal"});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-0.6, 0.6), step(-0.03, 0.03);
  std::size_t compared = 0;
  for (int trial = 0; trial < 6; ++trial) {
    JointValues q0, q1;
    for (const std::string& joint : {"arm_joint_1", "arm_joint_2", "arm_joint_4", "arm_joint_6",
                                     "finger_1_proximal_joint", "finger_2_proximal_joint", "finger_3_distal_joint"}) {
      q0[joint] = angle(rng);
      q1[joint] = q0[joint] + step(rng);
    }
    MotionEstimationGenerator motion(robot, config);
    (void)motion.generate(q0, 0.0);
    const HypothesisCloud got = motion.generate(q1, 0.1), want = leading_by_full_scan(robot, config, q0, q1);
    ASSERT_EQ(got.size(), want.size()) << "trial " << trial;
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(got.x_m[i]), std::bit_cast<std::uint64_t>(want.x_m[i])) << i;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(got.y_m[i]), std::bit_cast<std::uint64_t>(want.y_m[i])) << i;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(got.z_m[i]), std::bit_cast<std::uint64_t>(want.z_m[i])) << i;
    }
    compared += got.size();
  }
  EXPECT_GT(compared, 500u) << "the trials should move the hand enough to predict a leading surface";
}

TEST(FingerPoseGenerator, DeflectedCompliantJointCoversItsFinger) {
  const RobotModel robot = shipped();
  const SensorModel sensors = SensorModel::from_yaml_file(kRobot + "/sensors.yml", robot);
  FingerPoseGenerator fingers(robot, sensors.compliant_joints);
  JointValues q{{"finger_1_distal_joint", 0.2}, {"finger_2_distal_joint", 0.2}, {"finger_3_distal_joint", 0.2}};
  EXPECT_EQ(fingers.generate(q, true, 0.0).size(), 0u) << "while actuated the references follow";
  EXPECT_EQ(fingers.generate(q, false, 0.1).size(), 0u) << "at rest, no deviation";
  q["finger_1_distal_joint"] = 0.21;
  EXPECT_EQ(fingers.generate(q, false, 0.2).size(), 0u) << "below the threshold";
  q["finger_1_distal_joint"] = 0.35;
  const HypothesisCloud cloud = fingers.generate(q, false, 0.3);
  ASSERT_GT(cloud.size(), 10u);
  double mass = 0;
  for (const double p : cloud.likelihood) mass += p;
  EXPECT_NEAR(mass, 1.0, 1e-12);
  EXPECT_LT(off_surface(robot, q, {"finger_1_distal"}, cloud), 1e-9) << "only the deflected finger's distal link";
  EXPECT_EQ(fingers.generate(q, true, 0.4).size(), 0u) << "actuating the hand resets";
  EXPECT_EQ(fingers.generate(q, false, 0.5).size(), 0u);
}

// A parallel gripper whose right finger follows the left (<mimic>): a push that deflects the left
// finger's joint moves both fingers, so both fingers' surfaces are hypotheses.
TEST(FingerPoseGenerator, ADeflectedLeaderCoversTheFingerThatMimicsIt) {
  RobotModel robot = RobotModel::from_urdf_string(R"(<robot name="gripper">
  <link name="palm"/><link name="left"/><link name="right"/>
  <joint name="left_joint" type="prismatic"><parent link="palm"/><child link="left"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
  <joint name="right_joint" type="prismatic"><parent link="palm"/><child link="right"/>
    <axis xyz="0 1 0"/><limit lower="-0.04" upper="0" effort="1" velocity="1"/><mimic joint="left_joint" multiplier="-1"/></joint>
</robot>)",
                                                  "gripper.urdf");
  const std::string spheres = (std::filesystem::temp_directory_path() / "cf_gripper_spheres.yml").string();
  std::ofstream(spheres)
      << "collision_spheres:\n  left: [{center: [0, 0, 0.02], radius: 0.008}]\n"
         "  right: [{center: [0, 0, 0.02], radius: 0.008}]\n  palm: [{center: [0, 0, 0], radius: 0.02}]\n";
  robot.load_sphere_yaml(spheres);
  std::filesystem::remove(spheres);
  FingerPoseConfig config;
  config.threshold_rad = 0.005;  // a prismatic finger: 5 mm
  FingerPoseGenerator fingers(robot, {robot.joint_index("left_joint")}, config);
  JointValues q{{"left_joint", 0.02}};
  EXPECT_EQ(fingers.generate(q, false, 0.0).size(), 0u) << "the reference";
  q["left_joint"] = 0.03;  // pushed open by 1 cm
  const HypothesisCloud cloud = fingers.generate(q, false, 0.1);
  ASSERT_GT(cloud.size(), 10u);
  EXPECT_LT(off_surface(robot, q, {"left", "right"}, cloud), 1e-9);
  std::size_t on_right = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) on_right += cloud.y_m[i] < 0;  // the right finger is at y = -0.03
  EXPECT_GT(on_right, cloud.size() / 4) << "the coupled finger is covered too";
  EXPECT_LT(on_right, cloud.size()) << "and the leader's finger";
}

TEST(NullBoxGenerator, SamplesBoxesAsNullHypotheses) {
  const HypothesisCloud cloud = null_box_cloud({{{0, 0, 0}, {0.01, 0.01, 0.01}}}, 2.0);
  ASSERT_EQ(cloud.size(), 8u);
  EXPECT_EQ(cloud.type, HypothesisType::kNull);
  EXPECT_DOUBLE_EQ(cloud.x_m[0], 0.0025);
  EXPECT_DOUBLE_EQ(cloud.t_s, 2.0);
  EXPECT_THROW(null_box_cloud({{{0, 0, 0}, {-1, 0, 0}}}, 0.0), InputError);
  EXPECT_THROW(null_box_cloud({{{0, 0, 0}, {100, 100, 100}}}, 0.0), InputError);
}

}  // namespace
}  // namespace contactfuse
