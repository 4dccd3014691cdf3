// SurfaceSampler (cached per link) against the reference kernel sample_sphere_surfaces.
#include <random>

#include <gtest/gtest.h>

#include "geometry/spheres.hpp"
#include "generators/surface_sampler.hpp"

namespace contactfuse {
namespace {

TEST(SurfaceSampler, SamplesTheSameSurfaceAsTheReference) {
  RobotModel robot = RobotModel::from_urdf_file(CONTACTFUSE_DATA_DIR "/robot/robot.urdf");
  robot.load_sphere_yaml(CONTACTFUSE_DATA_DIR "/robot/spheres.yml");
  const std::vector<std::string> hand{"palm_link",       "finger_1_proximal", "finger_1_distal", "finger_2_proximal",
                                      "finger_2_distal", "finger_3_proximal", "finger_3_distal"};
  std::vector<int> hand_index;
  for (const std::string& l : hand) hand_index.push_back(robot.link_index(l));
  const SurfaceSampler all(robot, {}, 0.005), hand_only(robot, hand_index, 0.004);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  for (int trial = 0; trial < 6; ++trial) {
    std::map<std::string, double> q;
    for (const RobotJoint& j : robot.joints())
      if (j.type != JointType::kFixed) q[j.name] = angle(rng);  // clamped to the limits by FK
    const LinkPoses poses = robot.forward_kinematics(q);
    const auto compare = [&](const SurfaceSampler& sampler, const std::vector<int>& selected,
                             const std::vector<std::string>& names, double spacing) {
      SphereCloud spheres;
      robot.spheres_in_root(poses, names, spheres);
      std::vector<double> rx, ry, rz, x, y, z;
      kernels::sample_sphere_surfaces({spheres.cx, spheres.cy, spheres.cz, spheres.r}, spacing, rx, ry, rz);
      sampler.sample(poses, selected, x, y, z);
      ASSERT_GT(x.size(), 100u);
      // Each link's lattice turns with the link (the reference's is fixed to the root axes), so the
      // points differ but sample the same surface: as many, all on it, none far from a reference point.
      EXPECT_NEAR(static_cast<double>(x.size()), static_cast<double>(rx.size()), 0.03 * static_cast<double>(rx.size()));
      std::vector<double> d(x.size());
      kernels::signed_distance_to_spheres({spheres.cx, spheres.cy, spheres.cz, spheres.r}, {x, y, z}, d);
      for (std::size_t i = 0; i < d.size(); ++i)
        ASSERT_NEAR(d[i], 0.0, 1e-9) << "point " << i << " is not on the union's surface";
      if (rx.size() > 6000) return;  // the coverage check below is quadratic
      double worst = 0.0;
      for (std::size_t i = 0; i < rx.size(); ++i) {
        double nearest = 1e9;
        for (std::size_t k = 0; k < x.size(); ++k)
          nearest = std::min(nearest, std::hypot(x[k] - rx[i], y[k] - ry[i], z[k] - rz[i]));
        worst = std::max(worst, nearest);
      }
      EXPECT_LT(worst, 1.5 * spacing) << "trial " << trial << ": a part of the surface is not sampled";
    };
    compare(all, {}, {}, 0.005);
    compare(hand_only, {}, hand, 0.004);
    compare(hand_only, {hand_index[0], hand_index[2]}, {hand[0], hand[2]}, 0.004);  // a subset: coverage among it only
  }
}

}  // namespace
}  // namespace contactfuse
