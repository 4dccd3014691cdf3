// The simulated depth camera and the segmentation after it: depth noise growing as z², disparity
// steps, a box in front of a wall at the right depths, grazing and random dropouts, windows, and the
// segmentation removing table and robot points (fixed seeds; binomial and sampling bounds).
#include <cmath>

#include <gtest/gtest.h>

#include "contactfuse/sim/depth_camera_model.hpp"
#include "contactfuse/sim/sphere_mesh.hpp"

namespace contactfuse {
namespace {

DepthCamera small_camera() {  // 64 × 48 px with a 34° × 26° view: a Kinect's optics, fewer pixels
  DepthCamera c;
  c.link = 0;
  c.width = 64, c.height = 48;
  c.fx = c.fy = 105;
  c.cx = 31.5, c.cy = 23.5;
  return c;
}

/// A 20 cm box whose front face is at z = 1 m before a wall at z = 2 m; the camera at the origin looks
/// along +z (optical frame = root frame).
Scene box_and_wall() {
  Scene s;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0, 0, 2.005);
  s.add_mesh("wall", TriangleMesh::box({4, 4, 0.01}), pose);
  pose.translation() = Eigen::Vector3d(0, 0, 1.1);
  s.add_mesh("box", TriangleMesh::box({0.2, 0.2, 0.2}), pose);
  s.commit();
  return s;
}

/// Half a disparity step of depth at z: the most quantisation moves a depth.
double half_step_m(double z, double fx, const DepthCameraModelConfig& c) {
  return z * z / (fx * c.baseline_m) * c.disparity_step_px / 2 * 1.01;
}

TEST(DepthCameraModel, AxialSigmaGrowsAsDepthSquaredAndDepthsLieOnTheDisparityLadder) {
  const DepthCameraModelConfig config;
  NoiseStream noise(1, "test/depth");
  const int n = 100000;
  double sd[2];
  for (int i = 0; i < 2; ++i) {
    const double z = i + 1.0;
    double sum = 0, sum2 = 0;
    for (int k = 0; k < n; ++k) {
      const double m = measured_depth_m(z, 525, config, noise);
      sum += m, sum2 += m * m;
    }
    const double mean = sum / n;
    sd[i] = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(mean, z, 1e-3) << "z = " << z;
    // σ² = (a z²)² + Δ²/12 (rounding to steps Δ ∝ z²): both terms grow as z⁴.
    const double step = z * z / (525 * config.baseline_m) * config.disparity_step_px;
    EXPECT_NEAR(sd[i], std::sqrt(std::pow(config.axial_noise_per_m * z * z, 2) + step * step / 12), 0.05 * sd[i])
        << "z = " << z;
  }
  EXPECT_NEAR(sd[1] / sd[0], 4.0, 0.2);
  // Noise off: the depth is on the ladder f·b/(k·step), within half a step of the truth.
  DepthCameraModelConfig quiet;
  quiet.noise_scale = 0;
  for (const double z : {0.7, 1.0, 1.61, 2.5, 3.9}) {
    const double m = measured_depth_m(z, 525, quiet, noise);
    const double k = 525 * quiet.baseline_m / m / quiet.disparity_step_px;
    EXPECT_NEAR(k, std::round(k), 1e-9) << z;
    EXPECT_NEAR(m, z, half_step_m(z, 525, quiet)) << z;
  }
  EXPECT_TRUE(std::isnan(measured_depth_m(0.3, 525, quiet, noise))) << "nearer than the working range";
  EXPECT_TRUE(std::isnan(measured_depth_m(4.5, 525, quiet, noise))) << "beyond it";
  quiet.disparity_step_px = 0;
  EXPECT_EQ(measured_depth_m(1.2345, 525, quiet, noise), 1.2345);
}

TEST(DepthCameraModel, ABoxBeforeAWallIsSeenAtItsDepth) {
  const Scene scene = box_and_wall();
  const DepthCamera camera = small_camera();
  DepthCameraModelConfig quiet;
  quiet.noise_scale = 0;
  NoiseStream noise(2, "test/render");
  const PointCloudSoA cloud = render_depth(scene, camera, Eigen::Isometry3d::Identity(), quiet, noise);
  ASSERT_EQ(cloud.size(), 64u * 48u) << "every pixel sees the box or the wall, frontally";
  int on_box = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const bool box = std::abs(cloud.z[i] - 1.0) <= half_step_m(1.0, camera.fx, quiet);
    EXPECT_TRUE(box || std::abs(cloud.z[i] - 2.0) <= half_step_m(2.0, camera.fx, quiet)) << cloud.z[i];
    if (box) {
      ++on_box;
      EXPECT_LE(std::abs(cloud.x[i]), 0.1 + 0.5 / camera.fx * cloud.z[i]);
      EXPECT_LE(std::abs(cloud.y[i]), 0.1 + 0.5 / camera.fy * cloud.z[i]);
    }
  }
  EXPECT_GE(on_box, 20 * 20);  // the 20 cm face spans 21 pixels at 1 m
  EXPECT_LE(on_box, 22 * 22);

  // The box's window holds all of it.
  const PixelWindow roi =
      box_window(camera, Eigen::Isometry3d::Identity(),
                 Eigen::AlignedBox3d(Eigen::Vector3d(-0.1, -0.1, 1.0), Eigen::Vector3d(0.1, 0.1, 1.2)), 0.02);
  EXPECT_FALSE(roi.empty());
  EXPECT_LT((roi.u_end - roi.u_begin) * (roi.v_end - roi.v_begin), 64 * 48);
  const PointCloudSoA part = render_depth(scene, camera, Eigen::Isometry3d::Identity(), quiet, noise, roi);
  int part_on_box = 0;
  for (std::size_t i = 0; i < part.size(); ++i) part_on_box += std::abs(part.z[i] - 1.0) < 0.1;
  EXPECT_EQ(part_on_box, on_box);

  // With noise: the same seed renders the same cloud; the box face still near 1 m.
  const DepthCameraModelConfig config;
  NoiseStream a(3, "box/0/depth"), b(3, "box/0/depth");
  const PointCloudSoA first = render_depth(scene, camera, Eigen::Isometry3d::Identity(), config, a);
  const PointCloudSoA second = render_depth(scene, camera, Eigen::Isometry3d::Identity(), config, b);
  EXPECT_EQ(first.x, second.x);
  EXPECT_EQ(first.z, second.z);
}

TEST(DepthCameraModel, GrazingSurfacesAndRandomHolesDropPixels) {
  const DepthCamera camera = small_camera();
  const auto tilted = [](double angle_rad) {  // a plane 1.5 m ahead, its normal angle_rad away from the view
    Scene s;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(0, 0, 1.5);
    pose.linear() = Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
    s.add_mesh("plane", TriangleMesh::box({3, 3, 0.001}), pose);
    s.commit();
    return s;
  };
  // A plane through the view has an incidence that changes along it: cos = cos(angle)·1.5 m / z. With a
  // cut-off of 0.3, the 85° plane returns nowhere in the working range (z ≥ 0.5 m: cos ≤ 0.26) and the
  // 50° one everywhere (z ≤ 2.65 m: cos ≥ 0.34).
  DepthCameraModelConfig quiet, all_incidence;
  quiet.noise_scale = 0;
  quiet.min_incidence_cos = 0.3;
  all_incidence = quiet;
  all_incidence.min_incidence_cos = 0;
  NoiseStream noise(4, "test/grazing");
  const double deg = M_PI / 180;
  const Scene steep = tilted(85 * deg), moderate = tilted(50 * deg);
  const std::size_t steep_hits =
      render_depth(steep, camera, Eigen::Isometry3d::Identity(), all_incidence, noise).size();
  const std::size_t steep_kept = render_depth(steep, camera, Eigen::Isometry3d::Identity(), quiet, noise).size();
  EXPECT_GT(steep_hits, 100u);
  EXPECT_LT(steep_kept, steep_hits / 10) << "the pattern does not return from a surface seen edge-on";
  EXPECT_EQ(render_depth(moderate, camera, Eigen::Isometry3d::Identity(), quiet, noise).size(),
            render_depth(moderate, camera, Eigen::Isometry3d::Identity(), all_incidence, noise).size());

  // Random holes only: the kept fraction is 1 − p within a binomial bound.
  DepthCameraModelConfig holes;
  holes.axial_noise_per_m = holes.lateral_jitter_px = 0;
  holes.dropout_probability = 0.05;
  const Scene wall = box_and_wall();
  std::size_t kept = 0;
  const int frames = 20, pixels = 64 * 48 * frames;
  for (int f = 0; f < frames; ++f)
    kept += render_depth(wall, camera, Eigen::Isometry3d::Identity(), holes, noise).size();
  EXPECT_NEAR(static_cast<double>(kept), pixels * 0.95, 3.3 * std::sqrt(pixels * 0.05 * 0.95));

  DepthCameraModelConfig bad;
  bad.max_range_m = 0.1;
  try {
    bad.validate();
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_range_m"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(bad == DepthCameraModelConfig{});
}

TEST(Segmentation, RemovesTableRobotAndFarPoints) {
  PointCloudSoA cloud;
  const auto add = [&](double x, double y, double z) {
    cloud.x.push_back(x), cloud.y.push_back(y), cloud.z.push_back(z);
  };
  add(1.05, 0.02, 0.003);  // table: within 1 cm of z = 0
  add(1.00, 0.00, 0.10);  // object
  add(0.95, 0.00, 0.175);  // 2.5 cm from a 2 cm sphere's centre: within the 1 cm margin, robot
  add(0.95, 0.00, 0.185);  // 3.5 cm: kept (a hand point beyond the margin survives, as in a real pipeline)
  add(1.02, 0.05, 0.20);  // object
  add(1.50, 0.00, 0.10);  // outside the crop box (x > 1 + 0.16)
  add(1.00, 0.00, -0.05);  // under the table
  SphereCloud robot;
  robot.cx = {0.95}, robot.cy = {0.0}, robot.cz = {0.15}, robot.r = {0.02}, robot.link = {0};
  const PointCloudSoA kept = segment_object(cloud, robot, {1.0, 0.0, 0.0});
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept.z, (std::vector<double>{0.10, 0.185, 0.20}));
  SegmentationConfig no_self;
  no_self.robot_margin_m = 0;
  EXPECT_EQ(segment_object(cloud, {}, {1.0, 0.0, 0.0}, no_self).size(), 4u) << "no robot: only table and crop remove";
  SegmentationConfig bad;
  bad.crop_max_m.z() = -0.1;
  EXPECT_FALSE(bad == SegmentationConfig{});
  try {
    bad.validate();
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("crop_max_m"), std::string::npos) << e.what();
  }
}

TEST(Segmentation, TheHandOccludesTheObjectAndSegmentationRemovesTableAndHand) {
  // A 10 × 10 × 20 cm box on the table, a 3 cm "fingertip" sphere 1.5 cm before its −x face, and the
  // camera 1 m away looking down at them (optical z forward, x right, y down), at fx = 210 px (depth
  // steps of 8 mm there).
  const Eigen::Vector3d eye(0.2, 0.0, 0.8), target(1.0, 0.0, 0.1);
  const Eigen::Vector3d z = (target - eye).normalized(), x = z.cross(Eigen::Vector3d::UnitZ()).normalized(),
                        y = z.cross(x);
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();
  camera_pose.linear() << x, y, z;
  camera_pose.translation() = eye;
  SphereCloud hand;
  hand.cx = {0.905}, hand.cy = {0.0}, hand.cz = {0.15}, hand.r = {0.03}, hand.link = {0};
  const auto scene_with = [&](bool with_hand) {
    Scene s;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(1.0, 0.0, 0.1);
    s.add_mesh("object", TriangleMesh::box({0.1, 0.1, 0.2}), pose);
    s.add_table_plane(0.0, 2.0);
    if (with_hand) {
      EXPECT_EQ(add_sphere_meshes(s, "hand", hand), 2);
    }
    s.commit();
    return s;
  };
  DepthCameraModelConfig quiet;
  quiet.noise_scale = 0;
  NoiseStream noise(5, "test/occlusion");
  DepthCamera camera = small_camera();
  camera.fx = camera.fy = 210;
  const PointCloudSoA seen = render_depth(scene_with(true), camera, camera_pose, quiet, noise);
  const PointCloudSoA bare = render_depth(scene_with(false), camera, camera_pose, quiet, noise);
  const Eigen::Vector3d centre(0.905, 0.0, 0.15);
  const auto count = [](const PointCloudSoA& c, auto&& keep) {
    int n = 0;
    for (std::size_t i = 0; i < c.size(); ++i) n += keep(Eigen::Vector3d(c.x[i], c.y[i], c.z[i]));
    return n;
  };
  const auto on_hand = [&](const Eigen::Vector3d& p) { return (p - centre).norm() <= 0.03 + 0.005; };
  const auto on_box = [](const Eigen::Vector3d& p) {
    return std::abs(p.x() - 1.0) <= 0.06 && std::abs(p.y()) <= 0.06 && p.z() > 0.01 && p.z() <= 0.21;
  };
  EXPECT_GT(count(seen, on_hand), 5) << "the camera sees the fingertip";
  EXPECT_EQ(count(bare, on_hand), 0);
  EXPECT_LT(count(seen, on_box) + count(seen, on_hand), count(bare, on_box) + 5) << "…and not the box behind it";
  EXPECT_LT(count(seen, on_box), count(bare, on_box));

  const PointCloudSoA object = segment_object(seen, hand, {1.0, 0.0, 0.0});
  EXPECT_EQ(count(object, on_hand), 0) << "the self filter removes the hand";
  EXPECT_EQ(count(object, [](const Eigen::Vector3d& p) { return p.z() <= 0.01; }), 0) << "the table band is gone";
  EXPECT_EQ(count(object, on_box), static_cast<int>(object.size())) << "what is left is the box";
  EXPECT_GT(object.size(), 100u);
}

TEST(SphereMesh, IcospheresCircumscribeTheirSpheres) {
  for (const int level : {0, 1, 2}) {
    const TriangleMesh m = icosphere(0.01, level);
    EXPECT_EQ(m.triangles.size(), 20u << (2 * level));
    for (const Eigen::Vector3i& t : m.triangles) {
      const Eigen::Vector3d &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
      const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
      EXPECT_GT(n.dot(a), 0) << "counter-clockwise seen from outside";
      EXPECT_GE(n.dot(a), 0.01 * (1 - 1e-12)) << "every face outside the sphere";
    }
  }
  EXPECT_THROW((void)icosphere(0.0), InputError);
  EXPECT_THROW((void)icosphere(1.0, 7), InputError);
}

}  // namespace
}  // namespace contactfuse
