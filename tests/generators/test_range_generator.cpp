#include <cmath>

#include <gtest/gtest.h>

#include "contactfuse/generators/range_generator.hpp"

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

/// The fingertip's +x side touches the box's −x face; the camera looks from the box's +x side, so
/// the touched face is occluded, as in the seed's experiment.
struct FingerAndBox {
  RobotModel robot = load_robot();
  const std::vector<std::string> finger{"finger_1_distal"};
  const LinkPoses touching = robot.forward_kinematics({});
  const LinkPoses away = robot.forward_kinematics({{"finger_1_proximal_joint", 0.9}});  // the hand 5 cm back
  const Eigen::Isometry3d& tip = touching[static_cast<std::size_t>(robot.link_index("finger_1_distal"))];
  const Eigen::Vector3d out = tip.linear() * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d touch = tip * Eigen::Vector3d(0.0099, 0, 0.0275);
  const Eigen::Vector3d size{0.06, 0.06, 0.06};
  Eigen::Isometry3d box = box_pose();
  const Eigen::Vector3d camera = box.translation() + 0.6 * out + Eigen::Vector3d(0, 0, 0.3);
  Scene table = table_under(box);  // static geometry behind the object: a plane under the box, perpendicular to z

  static RobotModel load_robot() {
    RobotModel r = RobotModel::from_urdf_file(kRobot + "/robot.urdf");
    r.load_sphere_yaml(kRobot + "/spheres.yml");
    return r;
  }
  Eigen::Isometry3d box_pose() const {
    Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
    b.linear() = tip.linear();
    b.translation() = touch + 0.03 * out;
    return b;
  }
  static Scene table_under(const Eigen::Isometry3d& b) {
    Scene t;
    t.add_table_plane(b.translation().z() - 0.2, 2.0);
    t.commit();
    return t;
  }
  PointCloudSoA seen(double shift_m) const {  // the box moved along `out`
    Eigen::Isometry3d moved = box;
    moved.translation() += shift_m * out;
    return seen_points(camera, moved, size);
  }
};

TEST(RangeGenerator, AnObjectPushedBeyondTmaxGivesHypothesesNextToTheHand) {
  const FingerAndBox s;
  const LinkPoses& touching = s.touching;
  const Eigen::Vector3d &out = s.out, &touch = s.touch;
  RangeGeneratorConfig config;
  config.links = s.finger;
  config.ogm_follows_object = false;  // the box moves away from the finger here; the OGM stays where the finger is
  RangeGenerator range(s.robot, s.table, config);
  EXPECT_DOUBLE_EQ(range.ogm_probability(touch), -1.0) << "before initialize()";
  EXPECT_THROW(range.generate(touching, PointCloudSoA{{0.0}, {0.0}, {0.0}}, 0.0), InputError) << "before initialize()";
  const PointCloudSoA before = s.seen(0.0);
  ASSERT_GT(before.size(), 500u);
  range.initialize(s.camera, before);
  EXPECT_GT(range.ogm_voxels(), before.size() / 10);
  EXPECT_DOUBLE_EQ(range.ogm_probability(Eigen::Vector3d(before.x[0], before.y[0], before.z[0])), 1.0);
  EXPECT_DOUBLE_EQ(range.ogm_probability(touch + 0.001 * out), 0.5) << "the touched face is occluded: unknown";

  // The hand pulled back 5 cm, the object still: no motion, nothing generated.
  EXPECT_EQ(range.generate(s.away, before, 0.1).size(), 0u);
  EXPECT_FALSE(range.last_motion());
  // A 1 mm shift is below T_max.
  EXPECT_EQ(range.generate(s.away, s.seen(0.001), 0.2).size(), 0u);
  // The finger touches and pushes the box 1.5 cm: motion, hypotheses where finger and OGM meet.
  const HypothesisCloud cloud = range.generate(touching, s.seen(0.015), 0.3);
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

TEST(RangeGenerator, TheContactIsHeldWhileTheHandStaysOnTheStillObject) {
  const FingerAndBox s;
  RangeGeneratorConfig config;
  config.links = s.finger;
  config.ogm_follows_object = false;
  RangeGenerator held(s.robot, s.table, config);
  config.hold_contact = false;  // the seed: hypotheses on frames of motion only
  RangeGenerator seed(s.robot, s.table, config);
  for (RangeGenerator* r : {&held, &seed}) {
    r->initialize(s.camera, s.seen(0.0));
    ASSERT_GT(r->generate(s.touching, s.seen(0.015), 0.1).size(), 0u);
  }
  // The push has stopped; the finger still presses: the held contact stays, the seed's is cleared.
  const HypothesisCloud still = held.generate(s.touching, s.seen(0.015), 0.2);
  EXPECT_FALSE(held.last_motion());
  ASSERT_GT(still.size(), 0u);
  double mass = 0;
  for (std::size_t i = 0; i < still.size(); ++i) {
    mass += still.likelihood[i];
    EXPECT_LT((Eigen::Vector3d(still.x_m[i], still.y_m[i], still.z_m[i]) - s.touch).norm(), 0.05);
  }
  EXPECT_NEAR(mass, 1.0, 1e-12) << "shares renormalised over what is held";
  EXPECT_EQ(seed.generate(s.touching, s.seen(0.015), 0.2).size(), 0u);
  // A frame whose cloud is empty (the hand hides the object) is a still frame, said once, not a failure.
  EXPECT_GT(held.generate(s.touching, PointCloudSoA{}, 0.25).size(), 0u) << "the held contact stays";
  ASSERT_EQ(held.last_warnings().size(), 1u);
  EXPECT_NE(held.last_warnings()[0].find("empty object cloud"), std::string::npos);
  // The hand lets go: the latch goes with it, and does not come back when the hand returns.
  EXPECT_EQ(held.generate(s.away, s.seen(0.015), 0.3).size(), 0u);
  EXPECT_EQ(held.generate(s.touching, s.seen(0.015), 0.4).size(), 0u);
}

TEST(RangeGenerator, ASparseCloudIsJoinedAtItsSpacingWithAWarning) {
  const FingerAndBox s;
  RangeGeneratorConfig config;
  config.links = s.finger;
  RangeGenerator range(s.robot, s.table, config);
  // A lattice of 10 × 10 points 2.5 cm apart facing the camera (a subsampled view), beyond the 2 cm gap.
  const Eigen::Vector3d toward = (s.camera - s.box.translation()).normalized();
  const Eigen::Vector3d u = toward.cross(Eigen::Vector3d::UnitZ()).normalized(), v = toward.cross(u);
  PointCloudSoA sparse;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const Eigen::Vector3d p = s.box.translation() + 0.025 * (i - 4.5) * u + 0.025 * (j - 4.5) * v;
      sparse.x.push_back(p.x()), sparse.y.push_back(p.y()), sparse.z.push_back(p.z());
    }
  range.initialize(s.camera, s.seen(0.0));
  EXPECT_TRUE(range.last_warnings().empty()) << "a dense view is used whole";
  range.initialize(s.camera, PointCloudSoA{{sparse.x[0]}, {sparse.y[0]}, {sparse.z[0]}});
  const std::size_t one_point_voxels = range.ogm_voxels();
  range.initialize(s.camera, sparse);
  ASSERT_FALSE(range.last_warnings().empty());
  EXPECT_NE(range.last_warnings()[0].find("2.5 cm apart (median), beyond cloud_cluster_gap_m 2 cm"), std::string::npos)
      << range.last_warnings()[0];
  EXPECT_GT(range.ogm_voxels(), 50 * one_point_voxels) << "the whole lattice builds the OGM, not one point";
  // Too few points for ICP: said, not silent.
  range.initialize(s.camera, PointCloudSoA{{sparse.x[0]}, {sparse.y[0]}, {sparse.z[0]}});
  bool few = false;
  for (const std::string& w : range.last_warnings()) few = few || w.find("too few to track") != std::string::npos;
  EXPECT_TRUE(few);
}

TEST(RangeGenerator, TheOgmPriorsAndTheVirtualSensorAreParameters) {
  const FingerAndBox s;
  const PointCloudSoA before = s.seen(0.0);
  const Eigen::Vector3d seen_point(before.x[0], before.y[0], before.z[0]), occluded = s.touch + 0.001 * s.out;
  RangeGeneratorConfig config;
  config.links = s.finger;
  config.ogm_seen_prior = 0.8;
  config.ogm_occluded_prior = 0.4;
  config.sensor_still = 0.1;
  config.sensor_still_surface = 0.25;  // the occluded voxel below is on the finger's surface
  config.sensor_surface = 0.7;
  config.ogm_follows_object = false;  // the OGM stays: the voxel checked is where it was
  RangeGenerator range(s.robot, s.table, config);
  range.initialize(s.camera, before);
  EXPECT_DOUBLE_EQ(range.ogm_probability(seen_point), 0.8);
  EXPECT_DOUBLE_EQ(range.ogm_probability(occluded), 0.4);
  // Still, the finger on the occluded voxel: Eq. 4.11 with P(z|c) = sensor_still_surface, not the seed's 0.
  EXPECT_EQ(range.generate(s.touching, before, 0.1).size(), 0u);
  const double still = 0.4 * 0.25 / (0.4 * 0.25 + 0.6 * 0.75);
  EXPECT_NEAR(range.ogm_probability(occluded), still, 1e-12);
  // Pushed: the surface voxels take P(z|c) = sensor_surface.
  (void)range.generate(s.touching, s.seen(0.015), 0.2);  // the OGM update is what is checked
  ASSERT_TRUE(range.last_motion());
  EXPECT_NEAR(range.ogm_probability(occluded), still * 0.7 / (still * 0.7 + (1 - still) * 0.3), 1e-12);
}

TEST(RangeGenerator, TheIcpAndTheRayStepAreParameters) {
  const FingerAndBox s;
  const PointCloudSoA before = s.seen(0.0);
  RangeGeneratorConfig config;
  config.links = s.finger;
  config.icp_max_correspondence_m = 1e-5;  // no two points of the moved box are this close: ICP fails
  RangeGenerator blind(s.robot, s.table, config);
  blind.initialize(s.camera, before);
  EXPECT_EQ(blind.generate(s.touching, s.seen(0.015), 0.1).size(), 0u);
  EXPECT_FALSE(blind.last_motion()) << "the push that the default ICP sees (test above) goes unseen";

  std::size_t voxels[2];
  for (const int k : {0, 1}) {
    RangeGeneratorConfig c;
    c.ogm_ray_step_voxels = k == 0 ? 0.1 : 1.0;
    RangeGenerator range(s.robot, s.table, c);
    range.initialize(s.camera, before);
    voxels[k] = range.ogm_voxels();
  }
  EXPECT_GT(voxels[0], voxels[1]) << "a ray stepping a whole voxel skips voxels it crosses";
}

TEST(RangeGenerator, ADenseViewCastsOneRayPerVoxel) {
  const FingerAndBox s;
  const PointCloudSoA view = s.seen(0.0);
  // The same view with 8 more points in each point's voxel, after it: a camera 8× denser.
  PointCloudSoA dense = view;
  for (int k = 1; k <= 8; ++k)
    for (std::size_t i = 0; i < view.size(); ++i) {
      const double v = 0.002, cx = (std::floor(view.x[i] / v) + 0.5) * v, cy = (std::floor(view.y[i] / v) + 0.5) * v,
                   cz = (std::floor(view.z[i] / v) + 0.5) * v;
      // Toward the voxel's centre: still in the point's voxel.
      dense.x.push_back(view.x[i] + (cx - view.x[i]) * k / 9.0),
          dense.y.push_back(view.y[i] + (cy - view.y[i]) * k / 9.0);
      dense.z.push_back(view.z[i] + (cz - view.z[i]) * k / 9.0);
    }
  std::size_t voxels[2][2];  // [one ray per voxel][dense]
  for (const bool one : {false, true})
    for (const bool more : {false, true}) {
      RangeGeneratorConfig c;
      c.ogm_one_ray_per_voxel = one;
      RangeGenerator range(s.robot, s.table, c);
      range.initialize(s.camera, more ? dense : view);
      voxels[one][more] = range.ogm_voxels();
      if (one && more) {  // the very OGM of the sparse view: same voxels, same probabilities
        RangeGenerator sparse(s.robot, s.table, c);
        sparse.initialize(s.camera, view);
        for (std::size_t i = 0; i < dense.size(); i += 7) {
          const Eigen::Vector3d p(dense.x[i], dense.y[i], dense.z[i]);
          ASSERT_EQ(range.ogm_probability(p), sparse.ogm_probability(p));
          const Eigen::Vector3d behind = p + 0.05 * (p - s.camera).normalized();
          ASSERT_EQ(range.ogm_probability(behind), sparse.ogm_probability(behind));
        }
      }
    }
  EXPECT_EQ(voxels[1][1], voxels[1][0]) << "the points a voxel adds cast no more rays";
  EXPECT_GE(voxels[0][1], voxels[0][0]) << "one ray per point (the seed) can only reach more voxels";
}

TEST(RangeGenerator, AFirstViewOverTheVoxelBoundFailsBeforeItTakesTheMemory) {
  const FingerAndBox s;
  RangeGeneratorConfig c;
  RangeGenerator full(s.robot, s.table, c);
  full.initialize(s.camera, s.seen(0.0));
  c.ogm_max_voxels = full.ogm_voxels() / 2;
  RangeGenerator bounded(s.robot, s.table, c);
  try {
    bounded.initialize(s.camera, s.seen(0.0));
    FAIL() << "a view of " << full.ogm_voxels() << " voxels was taken under a bound of " << c.ogm_max_voxels;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("generators.range.ogm_max_voxels"), std::string::npos) << e.what();
  }
  EXPECT_EQ(bounded.ogm_voxels(), 0u) << "nothing kept";
  c.ogm_max_voxels = full.ogm_voxels();  // exactly enough
  RangeGenerator enough(s.robot, s.table, c);
  enough.initialize(s.camera, s.seen(0.0));
  EXPECT_EQ(enough.ogm_voxels(), full.ogm_voxels());
  c.ogm_max_voxels = 0;
  EXPECT_THROW(c.validate(), InputError);
}

TEST(RangeGenerator, APushSlowerThanTmaxAFrameAddsUpAgainstTheAnchor) {
  const FingerAndBox s;
  for (const MotionReference reference : {MotionReference::kPrevious, MotionReference::kAnchor}) {
    RangeGeneratorConfig config;
    config.links = s.finger;
    config.motion_translation_m = 0.005;
    config.motion_reference = reference;
    config.robot_motion_window_s = 0.0;  // the hand stays away: what moves the box is not the point here
    RangeGenerator range(s.robot, s.table, config);
    range.initialize(s.camera, s.seen(0.0));
    // 2 mm a frame, the hand away: each step is below T_max, the third adds up to 6 mm.
    bool motion[3];
    for (int k = 0; k < 3; ++k) {
      (void)range.generate(s.away, s.seen(0.002 * (k + 1)), 0.1 * (k + 1));
      motion[k] = range.last_motion();
    }
    EXPECT_FALSE(motion[0] || motion[1]) << motion_reference_name(reference);
    EXPECT_EQ(motion[2], reference == MotionReference::kAnchor) << motion_reference_name(reference);
    // After a detected motion the anchor is that cloud: holding still is not motion.
    (void)range.generate(s.away, s.seen(0.006), 0.4);
    EXPECT_FALSE(range.last_motion()) << motion_reference_name(reference);
  }
}

TEST(RangeGenerator, AMotionCountsOnlyWhenTheRobotMovedJustBefore) {
  const FingerAndBox s;
  RangeGeneratorConfig config;
  config.links = s.finger;
  const auto run = [&](const LinkPoses& before) {  // the hand at `before` for two clouds, then touching
    RangeGenerator range(s.robot, s.table, config);
    range.initialize(s.camera, s.seen(0.0));
    (void)range.generate(before, s.seen(0.0), 0.1);
    (void)range.generate(before, s.seen(0.0), 0.2);
    const std::size_t a = range.generate(s.touching, s.seen(0.0), 0.3).size();
    const HypothesisCloud pushed = range.generate(s.touching, s.seen(0.015), 0.4);
    return std::pair{a, pushed.size()};
  };
  // The hand came in at 0.3 s and the box moved at 0.4 s (within robot_motion_window_s 0.15 s): a push.
  EXPECT_GT(run(s.away).second, 0u);
  // The hand had stood on the box since 0.1 s when it moved: not this hand's push, no hypotheses.
  EXPECT_EQ(run(s.touching).second, 0u);
  config.robot_motion_window_s = 0.0;  // off: any motion ICP sees (the seed)
  EXPECT_GT(run(s.touching).second, 0u);
  config.robot_motion_window_s = std::nan("");
  EXPECT_THROW(RangeGenerator(s.robot, s.table, config), InputError);
}

TEST(RangeGenerator, PointsNearTheTableAreDroppedAndAViewOfNothingElseBuildsNoGrid) {
  const FingerAndBox s;
  RangeGeneratorConfig config;
  config.links = s.finger;
  const double table_z = s.box.translation().z() - 0.2;  // the fixture's table plane
  PointCloudSoA on_table;  // a patch of table points up to 1.5 cm high
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      on_table.x.push_back(0.5 + 0.003 * i), on_table.y.push_back(0.003 * j),
          on_table.z.push_back(table_z + 0.015 * ((i + j) % 2));
  RangeGenerator range(s.robot, s.table, config);
  range.initialize(s.camera, on_table);
  EXPECT_EQ(range.ogm_voxels(), 0u) << "every point lies within table_clearance_m (2 cm) of the table";
  ASSERT_EQ(range.last_warnings().size(), 1u);
  EXPECT_NE(range.last_warnings()[0].find("table_clearance_m"), std::string::npos) << range.last_warnings()[0];
  // The box with that patch beside it: the patch makes no OGM voxel, so the grid is the box's alone.
  PointCloudSoA both = s.seen(0.0);
  const std::size_t box_points = both.size();
  RangeGenerator box_only(s.robot, s.table, config);
  box_only.initialize(s.camera, both);
  for (std::size_t k = 0; k < on_table.size(); ++k)
    both.x.push_back(on_table.x[k]), both.y.push_back(on_table.y[k]), both.z.push_back(on_table.z[k]);
  ASSERT_GT(box_points, 0u);
  RangeGenerator with_patch(s.robot, s.table, config);
  with_patch.initialize(s.camera, both);
  EXPECT_EQ(with_patch.ogm_voxels(), box_only.ogm_voxels());
  EXPECT_EQ(with_patch.ogm_probability(Eigen::Vector3d(0.5, 0.0, table_z)), -1.0);
  config.table_clearance_m = 0.0;  // the seed: every point
  RangeGenerator every(s.robot, s.table, config);
  every.initialize(s.camera, on_table);
  EXPECT_GT(every.ogm_voxels(), 0u);
  // A cloud all on the table after the first view is no motion test, with a warning, and no error.
  EXPECT_EQ(with_patch.generate(s.touching, on_table, 0.1).size(), 0u);
  EXPECT_FALSE(with_patch.last_motion());
  ASSERT_FALSE(with_patch.last_warnings().empty());
  EXPECT_NE(with_patch.last_warnings()[0].find("table_clearance_m"), std::string::npos);
}

TEST(RangeGenerator, TheOgmFollowsARigidMotionOfTheObject) {
  const FingerAndBox s;
  // The OGM is built with the box 15 mm beyond the finger; then the box moves 15 mm back, to where
  // the finger touches it.
  for (const bool follow : {false, true}) {
    RangeGeneratorConfig config;
    config.links = s.finger;
    config.ogm_follows_object = follow;
    RangeGenerator range(s.robot, s.table, config);
    const PointCloudSoA before = s.seen(0.015);
    range.initialize(s.camera, before);
    const Eigen::Vector3d seen_point(before.x[0], before.y[0], before.z[0]);
    const HypothesisCloud cloud = range.generate(s.touching, s.seen(0.0), 0.1);
    ASSERT_TRUE(range.last_motion());
    if (!follow) {
      EXPECT_DOUBLE_EQ(range.ogm_probability(seen_point), 1.0) << "the OGM stays where it was built";
      continue;
    }
    // The voxels went with the box: the first cloud's point is now 15 mm back (ICP's estimate, within
    // a voxel), and in front of the box where it was there is nothing.
    EXPECT_DOUBLE_EQ(range.ogm_probability(seen_point), -1.0);
    double best = -1;
    for (const double e : {-0.002, 0.0, 0.002})
      best = std::max(best, range.ogm_probability(seen_point - (0.015 + e) * s.out));
    EXPECT_GT(best, 0.0);
    // The hypotheses are where the finger meets the box now.
    ASSERT_GT(cloud.size(), 0u);
    double mass = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      mass += cloud.likelihood[i];
      const Eigen::Vector3d q(cloud.x_m[i], cloud.y_m[i], cloud.z_m[i]);
      EXPECT_LT(std::abs((q - s.touch).dot(s.out)), 0.025) << "across the fingertip";
      EXPECT_LT((q - s.touch).norm(), 0.05) << "along the fingertip";
    }
    EXPECT_NEAR(mass, 1.0, 1e-12);
  }
}

TEST(RangeGenerator, PointsApartFromTheObjectsCloudMakeNoOgmVoxels) {
  const FingerAndBox s;
  PointCloudSoA cloud = s.seen(0.0);
  const Eigen::Vector3d box_point(cloud.x[0], cloud.y[0], cloud.z[0]);
  // A patch the segmentation left behind (on the robot, say), 7 cm above the box's top: 3 x 3
  // points 4 mm apart, a component of its own at the default gap.
  const Eigen::Vector3d stray = s.box.translation() + Eigen::Vector3d(0, 0, 0.1);
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      cloud.x.push_back(stray.x() + 0.004 * i), cloud.y.push_back(stray.y() + 0.004 * j), cloud.z.push_back(stray.z());
  for (const double gap : {0.0, RangeGeneratorConfig{}.cloud_cluster_gap_m}) {
    RangeGeneratorConfig config;
    config.cloud_cluster_gap_m = gap;
    RangeGenerator range(s.robot, s.table, config);
    range.initialize(s.camera, cloud);
    EXPECT_DOUBLE_EQ(range.ogm_probability(box_point), 1.0) << "gap " << gap;
    EXPECT_DOUBLE_EQ(range.ogm_probability(stray), gap == 0.0 ? 1.0 : -1.0) << "gap " << gap;
    // The patch moves 3 cm (with the hand), the box stays: with the patch cut, no motion.
    PointCloudSoA later = cloud;
    for (std::size_t k = cloud.size() - 9; k < cloud.size(); ++k) later.x[k] += 0.03;
    (void)range.generate(s.away, later, 0.1);
    if (gap > 0) {
      EXPECT_FALSE(range.last_motion());
    }
  }
  RangeGeneratorConfig bad;
  bad.cloud_cluster_gap_m = -0.01;
  EXPECT_THROW(bad.validate(), InputError);
}

TEST(RangeGenerator, SharesFavourTheVoxelsTheRobotReaches) {
  const FingerAndBox s;
  double spread[2] = {0, 0};  // max / min share
  for (const bool weighted : {false, true}) {
    RangeGeneratorConfig config;
    config.links = s.finger;
    config.ogm_follows_object = false;
    config.share_lambda_m = weighted ? 0.0005 : 0.0;
    RangeGenerator range(s.robot, s.table, config);
    range.initialize(s.camera, s.seen(0.0));
    const HypothesisCloud cloud = range.generate(s.touching, s.seen(0.015), 0.1);
    ASSERT_GT(cloud.size(), 1u);
    double mass = 0, lo = 1, hi = 0;
    for (const double p : cloud.likelihood) mass += p, lo = std::min(lo, p), hi = std::max(hi, p);
    EXPECT_NEAR(mass, 1.0, 1e-12) << "Eq. 4.1 either way";
    spread[weighted] = hi / lo;
  }
  EXPECT_DOUBLE_EQ(spread[0], 1.0) << "the seed's 1/n";
  EXPECT_GT(spread[1], 2.0) << "Eq. 4.5: a voxel 3 mm outside the finger weighs far less than one it reaches";
}

}  // namespace
}  // namespace contactfuse
