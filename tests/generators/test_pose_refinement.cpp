#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "contactfuse/generators/pose_refinement.hpp"

namespace contactfuse {
namespace {

/// The faces of a 6 × 16 × 22 cm box (base at z = 0, as data/objects/box.obj) that a camera above,
/// in front (−x) and to the side (−y) sees, sampled every 4 mm at `pose`, with Gaussian noise.
PointCloudSoA seen_box(const Eigen::Isometry3d& pose, double noise_m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, noise_m);
  PointCloudSoA c;
  const auto add = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = pose * p + Eigen::Vector3d(n(rng), n(rng), n(rng));
    c.x.push_back(q.x()), c.y.push_back(q.y()), c.z.push_back(q.z());
  };
  for (double y = -0.078; y <= 0.078; y += 0.004) {
    for (double x = -0.028; x <= 0.028; x += 0.004) add({x, y, 0.22});  // top
    for (double z = 0.002; z <= 0.218; z += 0.004) add({-0.03, y, z});  // front
  }
  for (double x = -0.028; x <= 0.028; x += 0.004)
    for (double z = 0.002; z <= 0.218; z += 0.004) add({x, -0.08, z});  // side
  return c;
}

Scene box_scene() {
  TriangleMesh box = TriangleMesh::box({0.06, 0.16, 0.22});
  for (Eigen::Vector3d& v : box.vertices) v.z() += 0.11;
  Scene s;
  s.add_mesh("box", box, Eigen::Isometry3d::Identity());
  s.commit();
  return s;
}

TEST(ObjectPoseRefinement, RecoversTheSeedsPoseErrorFromAPartialView) {
  const Scene object = box_scene();
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.translation() = Eigen::Vector3d(0.85, 0.0, 0.0);
  truth.rotate(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  const PointCloudSoA cloud = seen_box(truth, 0.001, 3);
  for (const Eigen::Vector3d& error : {Eigen::Vector3d(0.02, -0.015, 0.01), Eigen::Vector3d(-0.03, 0.025, -0.02)}) {
    Eigen::Isometry3d perceived = truth;
    perceived.translation() += error;
    const ObjectPoseRefinement r = refine_object_pose(object, cloud, perceived);
    ASSERT_TRUE(r.accepted) << r.reason;
    EXPECT_LT((r.pose.translation() - truth.translation()).norm(), 0.002) << "from " << error.transpose();
    EXPECT_LT(Eigen::AngleAxisd(r.pose.linear().transpose() * truth.linear()).angle(), 0.01);
    EXPECT_LT(r.rms_m, 0.003) << "about the depth noise";
    EXPECT_GT(r.used, 550u);
    EXPECT_LE(r.used, 600u) << "thinned to at most max_points";
  }
}

TEST(ObjectPoseRefinement, RefusesACloudThatIsNotTheObject) {
  const Scene object = box_scene();
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.translation() = Eigen::Vector3d(0.85, 0.0, 0.0);
  PointCloudSoA plane;  // a flat 30 cm square well away from the perceived box
  for (double x = -0.15; x <= 0.15; x += 0.01)
    for (double y = -0.15; y <= 0.15; y += 0.01)
      plane.x.push_back(0.85 + x), plane.y.push_back(y), plane.z.push_back(0.40);
  const ObjectPoseRefinement r = refine_object_pose(object, plane, truth);
  EXPECT_FALSE(r.accepted);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_TRUE(r.pose.isApprox(truth)) << "not accepted: the initial pose back";
  PointCloudSoA few = seen_box(truth, 0.0, 1);
  few.x.resize(10), few.y.resize(10), few.z.resize(10);
  EXPECT_FALSE(refine_object_pose(object, few, truth).accepted) << "fewer than min_points";
}

TEST(ObjectPoseRefinement, RecoversARotatedStartAndRefusesAFitThatLeavesMostOfTheCloudOff) {
  const Scene object = box_scene();
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.translation() = Eigen::Vector3d(0.85, 0.0, 0.0);
  const PointCloudSoA cloud = seen_box(truth, 0.001, 4);
  Eigen::Isometry3d start = truth;
  start.rotate(Eigen::AngleAxisd(0.1, Eigen::Vector3d(0.3, 0.2, 1.0).normalized()));
  start.translation() += Eigen::Vector3d(0.01, 0.01, -0.01);
  const ObjectPoseRefinement r = refine_object_pose(object, cloud, start);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_LT(Eigen::AngleAxisd(r.pose.linear().transpose() * truth.linear()).angle(), 0.01);
  EXPECT_LT((r.pose.translation() - truth.translation()).norm(), 0.003);
  // A 40 × 40 cm plane 5 mm above the box's top: ICP can lay the top on it, but most of the plane
  // stays off the box, so the inlier fraction refuses it.
  PointCloudSoA plane;
  for (double x = -0.2; x <= 0.2; x += 0.01)
    for (double y = -0.2; y <= 0.2; y += 0.01)
      plane.x.push_back(0.85 + x), plane.y.push_back(y), plane.z.push_back(0.225);
  const ObjectPoseRefinement p = refine_object_pose(object, plane, truth);
  EXPECT_FALSE(p.accepted);
  EXPECT_NE(p.reason.find("min_inlier_fraction"), std::string::npos) << p.reason;
  // Noise ten times the camera's (16 mm): most points end off the surface's 6 mm band, refused.
  const ObjectPoseRefinement n = refine_object_pose(object, seen_box(truth, 0.016, 5), truth);
  EXPECT_FALSE(n.accepted);
  EXPECT_NE(n.reason.find("min_inlier_fraction"), std::string::npos) << n.reason;
  // And the residual gate, for a config whose bound is below what this noise leaves in the band.
  ObjectPoseRefinementConfig strict;
  strict.max_rms_m = 0.0005;
  const ObjectPoseRefinement q = refine_object_pose(object, seen_box(truth, 0.002, 6), truth, strict);
  EXPECT_FALSE(q.accepted);
  EXPECT_NE(q.reason.find("max_rms_m"), std::string::npos) << q.reason;
}

TEST(ObjectPoseRefinement, SkipsNonFinitePointsAndRejectsABadConfig) {
  const Scene object = box_scene();
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  PointCloudSoA cloud = seen_box(truth, 0.0, 1);
  const std::size_t finite = cloud.size();
  cloud.x.push_back(std::nan("")), cloud.y.push_back(0), cloud.z.push_back(0);
  ObjectPoseRefinementConfig c;
  c.max_points = 100000;
  const ObjectPoseRefinement r = refine_object_pose(object, cloud, truth, c);
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.used, finite);
  c.final_correspondence_m = 0.1;  // above the start radius
  EXPECT_THROW((void)refine_object_pose(object, cloud, truth, c), InputError);
}

}  // namespace
}  // namespace contactfuse
