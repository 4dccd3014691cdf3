#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "contactfuse/generators/force_torque_generator.hpp"
#include "contactfuse/core/hypothesis_space.hpp"
#include "contactfuse/generators/likelihood_laws.hpp"
#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/sensor_model.hpp"

namespace contactfuse {
namespace {

const std::string kRobot = CONTACTFUSE_DATA_DIR "/robot";

struct ArmAndHand {
  RobotDescription model = load_robot_description(kRobot);
  const RobotModel& robot = model.robot;
  const SensorModel& sensors = model.sensors;
  LinkPoses poses = robot.forward_kinematics(
      {{"arm_joint_2", 0.6}, {"arm_joint_4", -0.9}, {"finger_1_proximal_joint", 0.7}, {"finger_1_distal_joint", 0.3}});
  /// A point on finger 1's distal surface and a 5 N force along its inward normal. It is turned 0.5 rad
  /// about the finger's axis so that it does not sit on a voxel face (the finger's plane is y = 0.025).
  void finger_1_push(Eigen::Vector3d& p, Eigen::Vector3d& f) const {
    const Eigen::Isometry3d& pose = poses[static_cast<std::size_t>(robot.link_index("finger_1_distal"))];
    const Eigen::Vector3d normal = pose.linear() * Eigen::Vector3d(std::cos(0.5), std::sin(0.5), 0.0);
    p = pose * Eigen::Vector3d(0, 0, 0.0275) + 0.0099 * normal;
    f = -5.0 * normal;
  }
  /// The reading a wrist sensor gives for force f applied at point p (both in the root frame).
  void wrench_at(const Eigen::Vector3d& p, const Eigen::Vector3d& f, Eigen::Vector3d& force,
                 Eigen::Vector3d& torque) const {
    const Eigen::Isometry3d& s = poses[static_cast<std::size_t>(sensors.force_torque_link)];
    force = s.linear().transpose() * f;
    torque = s.linear().transpose() * (p - s.translation()).cross(f);
  }
};

TEST(LikelihoodLaws, FollowEquations43To45) {
  EXPECT_DOUBLE_EQ(binary_likelihood(0.3), 0.3);
  EXPECT_DOUBLE_EQ(value_likelihood(2.0, 8.0), 0.25);
  EXPECT_DOUBLE_EQ(value_likelihood(2.0, 0.0), 0.0) << "no normalisation without a positive maximum";
  EXPECT_DOUBLE_EQ(distance_likelihood(0.01, 0.01), 0.5);
  EXPECT_DOUBLE_EQ(distance_likelihood(0.0, 0.01), 1.0);
  EXPECT_DOUBLE_EQ(uniform_share(4), 0.25);
}

TEST(ForceTorqueGenerator, ForceOnAFingertipGivesHypothesesAlongItsLineOfAction) {
  const ArmAndHand s;
  const ForceTorqueGenerator ft(s.robot, s.sensors);
  Eigen::Vector3d p, f;
  s.finger_1_push(p, f);
  Eigen::Vector3d force, torque;
  s.wrench_at(p, f, force, torque);
  const HypothesisCloud cloud = ft.generate(force, torque, s.poses, 1.5);
  ASSERT_GT(cloud.size(), 0u);
  EXPECT_EQ(cloud.source, "force_torque");
  double mass = 0.0, nearest = 1e9;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d q(cloud.x_m[i], cloud.y_m[i], cloud.z_m[i]);
    mass += cloud.likelihood[i];
    nearest = std::min(nearest, (q - p).norm());
    // Within one 5 mm voxel of the line of action through p along f.
    const Eigen::Vector3d off = (q - p) - (q - p).dot(f.normalized()) * f.normalized();
    EXPECT_LT(off.norm(), 0.005) << "hypothesis " << i;
    EXPECT_TRUE(Eigen::Vector3d(cloud.fx_n[i], cloud.fy_n[i], cloud.fz_n[i]).isApprox(f, 1e-9));
  }
  EXPECT_NEAR(mass, 1.0, 1e-12) << "single-contact: Eq. 4.1";
  EXPECT_LT(nearest, 0.002) << "the true contact point is sampled";
  HypothesisSpace space;  // 5 mm voxels, as fuse uses
  space.add_cloud(cloud);
  EXPECT_TRUE(space.voxel_at(p)) << "the contact point's voxel holds a hypothesis";
}

TEST(ForceTorqueGenerator, NoContactBelowTheNoiseFloor) {
  const ArmAndHand s;
  const ForceTorqueGenerator ft(s.robot, s.sensors);
  EXPECT_EQ(ft.generate(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), s.poses, 0.0).size(), 0u);
  EXPECT_EQ(ft.generate(Eigen::Vector3d(0.3, 0.2, 0.1), Eigen::Vector3d(0.01, 0, 0), s.poses, 0.0).size(), 0u);
  EXPECT_FALSE(ft.hand_links().empty());
  for (const std::string& link : ft.hand_links()) EXPECT_EQ(link.rfind("arm_", 0), std::string::npos) << link;
}

TEST(ForceTorqueGenerator, PushOnlyDropsWhereTheLineLeavesTheFinger) {
  const ArmAndHand s;
  Eigen::Vector3d p, f;
  s.finger_1_push(p, f);
  Eigen::Vector3d force, torque;
  s.wrench_at(p, f, force, torque);
  // The line enters the finger at p and leaves it one diameter (19.8 mm) further along f.
  const auto exit_samples = [&](const HypothesisCloud& c) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const double along = (Eigen::Vector3d(c.x_m[i], c.y_m[i], c.z_m[i]) - p).dot(f.normalized());
      n += along > 0.014 && along < 0.026;
    }
    return n;
  };
  ForceTorqueGeneratorConfig seed_rule;
  seed_rule.push_only = false;
  seed_rule.first_entry_only = false;  // the seed: every place on the line
  const HypothesisCloud both =
      ForceTorqueGenerator(s.robot, s.sensors, seed_rule).generate(force, torque, s.poses, 0.0);
  const HypothesisCloud push = ForceTorqueGenerator(s.robot, s.sensors).generate(force, torque, s.poses, 0.0);
  EXPECT_GT(exit_samples(both), 0u) << "the seed's rule keeps the far side too";
  EXPECT_EQ(exit_samples(push), 0u) << "a contact there would have to pull";
  ASSERT_GT(push.size(), 0u);
  EXPECT_LT(push.size(), both.size());
  double mass = 0.0;
  for (const double l : push.likelihood) mass += l;
  EXPECT_NEAR(mass, 1.0, 1e-12);
}

TEST(ForceTorqueGenerator, TheFrictionConeAndTheFirstEntryKeepOnlyWhereTheForceCanPush) {
  const ArmAndHand s;
  const Eigen::Isometry3d& tip = s.poses[static_cast<std::size_t>(s.robot.link_index("finger_1_distal"))];
  const Eigen::Vector3d normal = tip.linear() * Eigen::Vector3d(std::cos(0.5), std::sin(0.5), 0.0);
  const Eigen::Vector3d axis = tip.linear() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d p = tip * Eigen::Vector3d(0, 0, 0.0275) + 0.0099 * normal;
  Eigen::Vector3d force, torque;
  const auto near_p = [&](const HypothesisCloud& c) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < c.size(); ++i) n += (Eigen::Vector3d(c.x_m[i], c.y_m[i], c.z_m[i]) - p).norm() < 0.004;
    return n;
  };
  // 80° from the inward normal: the line grazes the finger at p; no friction cone of μ < 5.7 holds it.
  const Eigen::Vector3d grazing = -5.0 * (std::cos(1.4) * normal + std::sin(1.4) * axis);
  s.wrench_at(p, grazing, force, torque);
  ForceTorqueGeneratorConfig any_push;
  any_push.friction_cone_rad = std::acos(0.0);
  EXPECT_GT(near_p(ForceTorqueGenerator(s.robot, s.sensors, any_push).generate(force, torque, s.poses, 0.0)), 0u);
  EXPECT_EQ(near_p(ForceTorqueGenerator(s.robot, s.sensors).generate(force, torque, s.poses, 0.0)), 0u)
      << "outside the default cone of 1 rad";
  // A push 20° off the normal is inside the cone; with first_entry_only the kept samples are one run
  // along f (no gap over entry_gap_m), starting where the line enters at p.
  const Eigen::Vector3d pushing = -5.0 * (std::cos(0.35) * normal + std::sin(0.35) * axis);
  s.wrench_at(p, pushing, force, torque);
  ForceTorqueGeneratorConfig every_entry;
  every_entry.first_entry_only = false;
  const HypothesisCloud all =
      ForceTorqueGenerator(s.robot, s.sensors, every_entry).generate(force, torque, s.poses, 0.0);
  const HypothesisCloud first = ForceTorqueGenerator(s.robot, s.sensors).generate(force, torque, s.poses, 0.0);
  ASSERT_GT(first.size(), 0u);
  EXPECT_GT(near_p(first), 0u);
  EXPECT_LE(first.size(), all.size());
  std::vector<double> along;
  for (std::size_t i = 0; i < first.size(); ++i)
    along.push_back((Eigen::Vector3d(first.x_m[i], first.y_m[i], first.z_m[i]) - p).dot(pushing.normalized()));
  std::sort(along.begin(), along.end());
  for (std::size_t k = 1; k < along.size(); ++k)
    EXPECT_LE(along[k] - along[k - 1], ForceTorqueGeneratorConfig{}.entry_gap_m + 1e-12);
  EXPECT_LT(along.front(), 0.004) << "the run starts at the entry point p";
  double mass = 0.0;
  for (const double l : first.likelihood) mass += l;
  EXPECT_NEAR(mass, 1.0, 1e-12);
  ForceTorqueGeneratorConfig bad;
  bad.friction_cone_rad = 2.0;
  EXPECT_THROW(ForceTorqueGenerator(s.robot, s.sensors, bad), InputError);
  bad = {};
  bad.entry_gap_m = 0.0;
  EXPECT_THROW(ForceTorqueGenerator(s.robot, s.sensors, bad), InputError);
}

TEST(ForceTorqueGenerator, ALineThatMissesTheHandByLessThanTheMissToleranceMeetsItWhereItPassesNearest) {
  const ArmAndHand s;
  Eigen::Vector3d p, f;
  s.finger_1_push(p, f);
  // The same push with its line 2.5 cm to the side of the finger, beyond surface_tolerance_m (1 cm)
  // of its 1 cm spheres: the noise of a weak reading can put it there.
  const Eigen::Isometry3d& tip = s.poses[static_cast<std::size_t>(s.robot.link_index("finger_1_distal"))];
  const Eigen::Vector3d side = f.normalized().cross(tip.linear() * Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d off = p + 0.025 * side;
  Eigen::Vector3d force, torque;
  s.wrench_at(off, f, force, torque);
  ForceTorqueGeneratorConfig strict;
  strict.miss_tolerance_m = 0.0;  // the seed: a line that misses makes nothing
  EXPECT_EQ(ForceTorqueGenerator(s.robot, s.sensors, strict).generate(force, torque, s.poses, 0.0).size(), 0u);
  const HypothesisCloud near = ForceTorqueGenerator(s.robot, s.sensors).generate(force, torque, s.poses, 0.0);
  ASSERT_GT(near.size(), 0u);
  SphereCloud hand;
  s.robot.spheres_in_root(s.poses, s.robot.links_in_subtree(s.sensors.force_torque_link), hand);
  double mass = 0.0;
  for (std::size_t i = 0; i < near.size(); ++i) {
    const Eigen::Vector3d q(near.x_m[i], near.y_m[i], near.z_m[i]);
    double gap = 1e9;
    for (std::size_t j = 0; j < hand.size(); ++j)
      gap = std::min(gap, (q - Eigen::Vector3d(hand.cx[j], hand.cy[j], hand.cz[j])).norm() - hand.r[j]);
    EXPECT_NEAR(gap, 0.0, 1e-9) << "projected onto the hand, hypothesis " << i;
    EXPECT_LT((q - p).norm(), 0.025) << "on the finger, on the side the line passes, hypothesis " << i;
    mass += near.likelihood[i];
  }
  EXPECT_NEAR(mass, 1.0, 1e-12);
  // 5 cm to the side is beyond the 3 cm miss tolerance: nothing.
  s.wrench_at(p + 0.05 * side, f, force, torque);
  EXPECT_EQ(ForceTorqueGenerator(s.robot, s.sensors).generate(force, torque, s.poses, 0.0).size(), 0u);
}

TEST(ForceTorqueGenerator, TheHandsWeightFromTheSensorFileIsTakenOffTheWrench) {
  const ArmAndHand s;
  Eigen::Vector3d p, f;
  s.finger_1_push(p, f);
  Eigen::Vector3d force, torque;
  s.wrench_at(p, f, force, torque);
  // The same contact read by a sensor zeroed unloaded: the 1.2 kg hand's weight at its centre of mass too.
  SensorModel heavy = s.sensors;
  heavy.hand_mass_kg = 1.2, heavy.hand_com_m = {0.0, 0.0, 0.09};
  const Eigen::Isometry3d& sensor = s.poses[static_cast<std::size_t>(s.sensors.force_torque_link)];
  const Eigen::Vector3d weight = sensor.linear().transpose() * Eigen::Vector3d(0, 0, -9.81 * 1.2);
  const Eigen::Vector3d raw_force = force + weight, raw_torque = torque + heavy.hand_com_m.cross(weight);
  const HypothesisCloud compensated = ForceTorqueGenerator(s.robot, s.sensors).generate(force, torque, s.poses, 0.0);
  const HypothesisCloud corrected = ForceTorqueGenerator(s.robot, heavy).generate(raw_force, raw_torque, s.poses, 0.0);
  ASSERT_GT(compensated.size(), 0u);
  ASSERT_EQ(corrected.size(), compensated.size());
  for (std::size_t i = 0; i < corrected.size(); ++i) EXPECT_NEAR(corrected.x_m[i], compensated.x_m[i], 1e-9);
  // Read as compensated, the raw wrench puts the contact elsewhere.
  const HypothesisCloud wrong = ForceTorqueGenerator(s.robot, s.sensors).generate(raw_force, raw_torque, s.poses, 0.0);
  double nearest = 1e9;
  for (std::size_t i = 0; i < wrong.size(); ++i)
    nearest = std::min(nearest, (Eigen::Vector3d(wrong.x_m[i], wrong.y_m[i], wrong.z_m[i]) - p).norm());
  EXPECT_GT(nearest, 0.01);
}

TEST(ForceTorqueGenerator, TheComponentFloorDecidesWhichFamiliesSample) {
  const ArmAndHand s;
  Eigen::Vector3d p, f;
  s.finger_1_push(p, f);
  Eigen::Vector3d force, torque;
  s.wrench_at(p, f, force, torque);
  const Eigen::Vector3d share = f.cwiseAbs() / f.norm();  // each component's fraction of |f|, root frame
  ASSERT_GT(share.minCoeff(), 0.01) << "with the default floor every family of Eq. 4.9 samples";
  ASSERT_LT(share.minCoeff(), 1.0 / std::sqrt(3.0));
  ForceTorqueGeneratorConfig largest;  // only components of at least |f|/√3: the largest one or two
  largest.component_floor = 1.0 / std::sqrt(3.0);
  const HypothesisCloud all = ForceTorqueGenerator(s.robot, s.sensors).generate(force, torque, s.poses, 0.0);
  const HypothesisCloud few = ForceTorqueGenerator(s.robot, s.sensors, largest).generate(force, torque, s.poses, 0.0);
  ASSERT_GT(few.size(), 0u) << "the largest component always samples";
  EXPECT_LT(few.size(), all.size()) << "fewer families, fewer samples on the same line";
  for (std::size_t i = 0; i < few.size(); ++i) {
    const Eigen::Vector3d q(few.x_m[i], few.y_m[i], few.z_m[i]);
    EXPECT_LT(((q - p) - (q - p).dot(f.normalized()) * f.normalized()).norm(), 0.005) << "on the line of action";
  }
}

}  // namespace
}  // namespace contactfuse
