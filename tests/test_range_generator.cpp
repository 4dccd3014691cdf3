#include <cmath>

#include <gtest/gtest.h>

#include "contactfuse/range_generator.hpp"

namespace contactfuse {
namespace {

const std::string kRobot = CONTACTFUSE_DATA_DIR "/robot";

/// What a depth camera at `camera` sees of `box` (and nothing else): ray-cast on a grid of directions.
PointCloudSoA seen_points(const Eigen::Vector3d& camera, const Eigen::Isometry3d& box, const Eigen::Vector3d& size) {
  Scene scene;
  scene.add_mesh("object", TriangleMesh::box(size), box);
  scene.commit();
  const Eigen::Vector3d forward = (box.translation() - camera).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized(), up = right.cross(forward);
  std::vector<double> ox, oy, oz, dx, dy, dz;
  for (int i = -60; i <= 60; ++i)
    for (int j = -60; j <= 60; ++j) {
      const Eigen::Vector3d d = forward + 0.002 * i * right + 0.002 * j * up;
      ox.push_back(camera.x()), oy.push_back(camera.y()), oz.push_back(camera.z());
      dx.push_back(d.x()), dy.push_back(d.y()), dz.push_back(d.z());
    }
  RayHits hits;
  scene.cast_rays({ox, oy, oz, dx, dy, dz}, hits);
  PointCloudSoA out;
  for (std::size_t k = 0; k < hits.t.size(); ++k)
    if (hits.geometry[k] == 0) {
      out.x.push_back(ox[k] + hits.t[k] * dx[k]), out.y.push_back(oy[k] + hits.t[k] * dy[k]);
      out.z.push_back(oz[k] + hits.t[k] * dz[k]);
    }
  return out;
}

TEST(RangeGenerator, AnObjectPushedBeyondTmaxGivesHypothesesNextToTheHand) {
  RobotModel robot = RobotModel::from_urdf_file(kRobot + "/robot.urdf");
  robot.load_sphere_yaml(kRobot + "/spheres.yml");
  const std::vector<std::string> finger{"finger_1_distal"};
  // The fingertip's +x side touches the box's −x face; the camera looks from the box's +x side, so
  // the touched face is occluded, as in the seed's experiment.
  const LinkPoses touching = robot.forward_kinematics({});
  const Eigen::Isometry3d& tip = touching[static_cast<std::size_t>(robot.link_index("finger_1_distal"))];
  const Eigen::Vector3d out = tip.linear() * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d touch = tip * Eigen::Vector3d(0.0099, 0, 0.0275);
  const Eigen::Vector3d size(0.06, 0.06, 0.06);
  Eigen::Isometry3d box = Eigen::Isometry3d::Identity();
  box.linear() = tip.linear();
  box.translation() = touch + 0.03 * out;
  const Eigen::Vector3d camera = box.translation() + 0.6 * out + Eigen::Vector3d(0, 0, 0.3);

  Scene table;  // static geometry behind the object: a plane under the box, perpendicular to z
  table.add_table_plane(box.translation().z() - 0.2, 2.0);
  table.commit();
  RangeGeneratorConfig config;
  config.links = finger;
  RangeGenerator range(robot, table, config);
  EXPECT_DOUBLE_EQ(range.ogm_probability(touch), -1.0) << "before initialize()";
  EXPECT_THROW(range.generate(touching, PointCloudSoA{{0.0}, {0.0}, {0.0}}, 0.0), InputError) << "before initialize()";
  const PointCloudSoA before = seen_points(camera, box, size);
  ASSERT_GT(before.size(), 500u);
  range.initialize(camera, before);
  EXPECT_GT(range.ogm_voxels(), before.size() / 10);
  EXPECT_DOUBLE_EQ(range.ogm_probability(Eigen::Vector3d(before.x[0], before.y[0], before.z[0])), 1.0);
  EXPECT_DOUBLE_EQ(range.ogm_probability(touch + 0.001 * out), 0.5) << "the touched face is occluded: unknown";

  // The hand pulled back 5 cm, the object still: no motion, nothing generated.
  const LinkPoses away = robot.forward_kinematics({{"finger_1_proximal_joint", 0.9}});
  EXPECT_EQ(range.generate(away, before, 0.1).size(), 0u);
  EXPECT_FALSE(range.last_motion());
  // A 1 mm shift is below T_max.
  Eigen::Isometry3d nudged = box;
  nudged.translation() += 0.001 * out;
  EXPECT_EQ(range.generate(away, seen_points(camera, nudged, size), 0.2).size(), 0u);
  // The finger touches and pushes the box 1.5 cm: motion, hypotheses where finger and OGM meet.
  Eigen::Isometry3d pushed = box;
  pushed.translation() += 0.015 * out;
  const HypothesisCloud cloud = range.generate(touching, seen_points(camera, pushed, size), 0.3);
  EXPECT_TRUE(range.last_motion());
  ASSERT_GT(cloud.size(), 0u);
  double mass = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    mass += cloud.likelihood[i];
    const Eigen::Vector3d q(cloud.x_m[i], cloud.y_m[i], cloud.z_m[i]);
    // Unknown (occluded) voxels behind the box from the camera also meet the finger: its whole
    // thickness can carry hypotheses, as in the seed when the hand has not swept that space.
    EXPECT_LT(std::abs((q - touch).dot(out)), 0.025) << "across the fingertip";
    EXPECT_LT((q - touch).norm(), 0.05) << "along the fingertip (55 mm long) that touches it";
  }
  EXPECT_NEAR(mass, 1.0, 1e-12);
}

}  // namespace
}  // namespace contactfuse
