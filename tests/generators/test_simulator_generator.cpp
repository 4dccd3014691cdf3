#include <cmath>

#include <gtest/gtest.h>

#include "contactfuse/generators/simulator_generator.hpp"

namespace contactfuse {
namespace {

const std::string kRobot = CONTACTFUSE_DATA_DIR "/robot";

TEST(SimulatorGenerator, PredictsContactsWhereTheHandMeetsTheObject) {
  RobotModel robot = RobotModel::from_urdf_file(kRobot + "/robot.urdf");
  robot.load_sphere_yaml(kRobot + "/spheres.yml");
  const std::vector<std::string> hand{"finger_1_distal"};
  SimulatorGenerator sim(robot, TriangleMesh::box({0.1, 0.1, 0.1}), {"simulator", 0.5, 0.003, 0.002, 0.0, 1, hand, {}});
  const LinkPoses poses = robot.forward_kinematics({});
  // A box whose −x face touches the fingertip's +x side at the pad centre.
  const Eigen::Isometry3d& tip = poses[static_cast<std::size_t>(robot.link_index("finger_1_distal"))];
  const Eigen::Vector3d touch = tip * Eigen::Vector3d(0.0099, 0, 0.0275),
                        outward = tip.linear() * Eigen::Vector3d::UnitX();
  Eigen::Isometry3d box = Eigen::Isometry3d::Identity();
  box.linear() = tip.linear();
  box.translation() = touch + 0.05 * outward;
  const HypothesisCloud cloud = sim.generate(poses, box, 1.0);
  ASSERT_GT(cloud.size(), 0u);
  EXPECT_EQ(cloud.type, HypothesisType::kSupport);
  EXPECT_DOUBLE_EQ(cloud.likelihood[0], 0.5);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d q(cloud.x_m[i], cloud.y_m[i], cloud.z_m[i]);
    EXPECT_LT(std::abs((q - touch).dot(outward)), 0.0031) << "within the tolerance of the face";
    EXPECT_LT((q - touch).norm(), 0.04) << "on the finger's side that meets the face (55 mm long)";
  }
  box.translation() += 0.05 * outward;  // 5 cm away: nothing predicted
  EXPECT_EQ(sim.generate(poses, box, 1.1).size(), 0u);
}

TEST(SimulatorGenerator, PoseNoiseIsSeededAndReproducible) {
  RobotModel robot = RobotModel::from_urdf_file(kRobot + "/robot.urdf");
  robot.load_sphere_yaml(kRobot + "/spheres.yml");
  SimulatorGeneratorConfig config;
  config.pose_noise_m = 0.02;
  config.links = {"palm_link", "finger_1_distal", "finger_2_distal", "finger_3_distal"};
  const LinkPoses poses = robot.forward_kinematics({});
  Eigen::Isometry3d box = Eigen::Isometry3d::Identity();
  box.translation() =
      poses[static_cast<std::size_t>(robot.link_index("palm_link"))].translation() + Eigen::Vector3d(0, 0, 0.12);
  SimulatorGenerator a(robot, TriangleMesh::box({0.08, 0.08, 0.08}), config),
      b(robot, TriangleMesh::box({0.08, 0.08, 0.08}), config);
  std::size_t differing = 0;
  for (int k = 0; k < 5; ++k) {
    const HypothesisCloud ca = a.generate(poses, box, k), cb = b.generate(poses, box, k);
    EXPECT_EQ(ca.x_m, cb.x_m) << "same seed, same noise";
    differing += ca.size();
  }
  EXPECT_GT(differing, 0u);
}

/// Points every 3 mm over the faces of an axis-aligned box (edge lengths `size`) at `pose`.
PointCloudSoA box_surface(const Eigen::Vector3d& size, const Eigen::Isometry3d& pose) {
  PointCloudSoA c;
  const Eigen::Vector3d h = size / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (const double side : {-1.0, 1.0}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (double a = -h[u]; a <= h[u]; a += 0.003)
        for (double b = -h[v]; b <= h[v]; b += 0.003) {
          Eigen::Vector3d p;
          p[axis] = side * h[axis], p[u] = a, p[v] = b;
          const Eigen::Vector3d q = pose * p;
          c.x.push_back(q.x()), c.y.push_back(q.y()), c.z.push_back(q.z());
        }
    }
  return c;
}

Eigen::Vector3d centroid(const HypothesisCloud& c) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < c.size(); ++i) sum += Eigen::Vector3d(c.x_m[i], c.y_m[i], c.z_m[i]);
  return sum / static_cast<double>(c.size());
}

TEST(SimulatorGenerator, RefinesAPosePerceivedTwoCentimetresOffOnTheObjectsCloud) {
  RobotModel robot = RobotModel::from_urdf_file(kRobot + "/robot.urdf");
  robot.load_sphere_yaml(kRobot + "/spheres.yml");
  SimulatorGeneratorConfig config;
  config.links = {"finger_1_distal"};
  const Eigen::Vector3d size(0.1, 0.1, 0.1);
  const LinkPoses poses = robot.forward_kinematics({});
  const Eigen::Isometry3d& tip = poses[static_cast<std::size_t>(robot.link_index("finger_1_distal"))];
  const Eigen::Vector3d touch = tip * Eigen::Vector3d(0.0099, 0, 0.0275),
                        outward = tip.linear() * Eigen::Vector3d::UnitX();
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = tip.linear();
  truth.translation() = touch + 0.05 * outward;
  Eigen::Isometry3d perceived = truth;
  perceived.translation() += Eigen::Vector3d(0.015, -0.012, 0.01);
  const PointCloudSoA cloud = box_surface(size, truth);

  SimulatorGenerator exact(robot, TriangleMesh::box(size), config);
  const HypothesisCloud at_truth = exact.generate(poses, truth, 0.0);
  ASSERT_GT(at_truth.size(), 0u);

  SimulatorGenerator refined(robot, TriangleMesh::box(size), config);
  const HypothesisCloud a = refined.generate(poses, perceived, 0.0, &cloud);
  ASSERT_TRUE(refined.last_refinement().accepted) << refined.last_refinement().reason;
  EXPECT_LT((refined.last_pose().translation() - truth.translation()).norm(), 0.001);
  ASSERT_GT(a.size(), 0u);
  EXPECT_LT((centroid(a) - centroid(at_truth)).norm(), 0.003);
  // The correction is kept for frames without a cloud.
  const HypothesisCloud b = refined.generate(poses, perceived, 0.1);
  EXPECT_EQ(b.x_m, a.x_m);

  config.refine.enabled = false;  // the seed: the perceived pose as given
  SimulatorGenerator seed(robot, TriangleMesh::box(size), config);
  const HypothesisCloud c = seed.generate(poses, perceived, 0.0, &cloud);
  EXPECT_TRUE((seed.last_pose().translation() - perceived.translation()).isZero());
  EXPECT_TRUE(c.size() == 0 || (centroid(c) - centroid(at_truth)).norm() > 0.005);
}

}  // namespace
}  // namespace contactfuse
