// Inverse kinematics on the shipped arm: the chain, reaching a pose, and a pose out of reach.
#include <gtest/gtest.h>

#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/sim/inverse_kinematics.hpp"

namespace contactfuse {
namespace {

TEST(InverseKinematics, TheArmChainIsTheMovableJointsFromTheRoot) {
  const RobotDescription model = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const auto chain = arm_chain(model.robot, "palm_link");
  ASSERT_EQ(chain.size(), 7u);
  for (std::size_t j = 0; j < 7; ++j) EXPECT_EQ(chain[j], "arm_joint_" + std::to_string(j + 1));
  EXPECT_THROW((void)arm_chain(model.robot, "no_such_link"), ModelError);
}

TEST(InverseKinematics, AMimicFollowerIsNoVariableOfTheChain) {
  // A telescoping arm whose second stage follows the first (<mimic>): the tip's chain is the leader only.
  const RobotModel robot = RobotModel::from_urdf_string(R"(<robot name="telescope">
  <link name="base"/><link name="stage1"/><link name="stage2"/>
  <joint name="lead" type="prismatic"><parent link="base"/><child link="stage1"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="follow" type="prismatic"><parent link="stage1"/><child link="stage2"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="1" velocity="1"/><mimic joint="lead"/></joint>
</robot>)",
                                                        "telescope.urdf");
  const auto chain = arm_chain(robot, "stage2");
  ASSERT_EQ(chain, std::vector<std::string>{"lead"});
  JointValues q{{"lead", 0.0}};
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() = Eigen::Vector3d(0.6, 0, 0);  // 0.3 each stage
  solve_ik(robot, chain, "stage2", target, q);
  EXPECT_NEAR(q.at("lead"), 0.3, 1e-9);
  EXPECT_EQ(q.count("follow"), 0u);
}

TEST(InverseKinematics, SolvedPosesReachTheTargetAndUnreachableOnesAreNamed) {
  const RobotDescription model = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const RobotModel& robot = model.robot;
  const auto chain = arm_chain(robot, "palm_link");
  JointValues q;
  for (const auto& j : chain) q[j] = 0.0;
  const Eigen::Isometry3d target = frame_of({0, 1, 0}, {0, 0, -1}, {0.7, 0.0, 0.35});
  solve_ik(robot, chain, "palm_link", target, q);
  const Eigen::Isometry3d reached =
      robot.forward_kinematics(q).at(static_cast<std::size_t>(robot.link_index("palm_link")));
  EXPECT_LT((reached.translation() - target.translation()).norm(), 1e-9);
  EXPECT_LT(Eigen::AngleAxisd(reached.linear().transpose() * target.linear()).angle(), 1e-8);
  for (const auto& name : chain) {  // within the limits
    const RobotJoint& joint = robot.joints()[static_cast<std::size_t>(robot.joint_index(name))];
    if (joint.limited) {
      EXPECT_TRUE(q[name] >= joint.lower && q[name] <= joint.upper) << name;
    }
  }
  JointValues far = q;
  IkConfig quick;  // out of reach: each of the 81 starts gives up after 50 steps, not 1000
  quick.max_iterations = 50;
  try {
    solve_ik(robot, chain, "palm_link", frame_of({0, 1, 0}, {0, 0, -1}, {5.0, 0.0, 0.35}), far, quick);
    ADD_FAILURE() << "a target 5 m away was reached";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("palm_link at (5, 0, 0.35)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace contactfuse
