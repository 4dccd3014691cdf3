// Ground truth of simulated touches on analytic cases: a sphere and a box, where the answers are known.
#include <cmath>

#include <gtest/gtest.h>

#include "contactfuse/sim/contact_truth.hpp"

namespace contactfuse {
namespace {

Scene unit_box() {  // a 10 cm cube centred on the origin: faces at ±0.05 m
  Scene s;
  s.add_mesh("box", TriangleMesh::box({0.1, 0.1, 0.1}), Eigen::Isometry3d::Identity());
  s.commit();
  return s;
}

SphereCloud spheres(std::initializer_list<std::array<double, 4>> list) {
  SphereCloud c;
  int link = 0;
  for (const auto& s : list)
    c.cx.push_back(s[0]), c.cy.push_back(s[1]), c.cz.push_back(s[2]), c.r.push_back(s[3]), c.link.push_back(link++);
  return c;
}

TEST(ContactTruth, TravelToFirstContactIsTheGapAlongTheDirection) {
  const Scene box = unit_box();
  // A 1 cm sphere 20 cm out on +x, moving along −x: it touches when its centre is at 0.06.
  EXPECT_NEAR(travel_to_contact(spheres({{0.2, 0, 0, 0.01}}), box, {-1, 0, 0}, 1.0), 0.14, 1e-6);
  // The nearer of two spheres decides; the direction need not be unit length.
  EXPECT_NEAR(travel_to_contact(spheres({{0.2, 0, 0, 0.01}, {0.0, 0.3, 0.0, 0.02}}), box, {0, -5, 0}, 1.0), 0.23, 1e-6);
  // Oblique: the sphere at (0.2, 0.2, 0) moving along −x misses the box (|y| > 0.05 + r).
  EXPECT_TRUE(std::isinf(travel_to_contact(spheres({{0.2, 0.2, 0, 0.01}}), box, {-1, 0, 0}, 1.0)));
  // Beyond the travel allowed: none.
  EXPECT_TRUE(std::isinf(travel_to_contact(spheres({{0.2, 0, 0, 0.01}}), box, {-1, 0, 0}, 0.1)));
  // Already touching: zero.
  EXPECT_NEAR(travel_to_contact(spheres({{0.06, 0, 0, 0.01}}), box, {-1, 0, 0}, 1.0), 0.0, 1e-6);
  EXPECT_THROW((void)travel_to_contact(spheres({{0.2, 0, 0, 0.01}}), box, {0, 0, 0}, 1.0), InputError);
}

TEST(ContactTruth, PatchesGroupNearbySpheresAndWeightTheirPointsByDepth) {
  const Scene box = unit_box();
  // Two spheres pressing the +x face 4 mm and 2 mm deep, 1 cm apart in y; one grazing the −z face;
  // one clear of the box.
  const auto c = true_contacts(
      spheres({{0.056, 0.0, 0, 0.01}, {0.058, 0.01, 0, 0.01}, {0, 0, -0.06, 0.01}, {0.3, 0, 0, 0.01}}), box);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].spheres, 2u);
  EXPECT_NEAR(c[0].depth_m, 0.004, 1e-9);
  EXPECT_EQ(c[0].link, 0) << "the deepest sphere's link";
  // Depth-weighted: (0.004·y0 + 0.002·y1) / 0.006 = 0.01/3.
  EXPECT_TRUE(c[0].position_m.isApprox(Eigen::Vector3d(0.05, 0.01 / 3, 0), 1e-9)) << c[0].position_m.transpose();
  EXPECT_TRUE(c[0].normal.isApprox(Eigen::Vector3d(1, 0, 0), 1e-9));
  EXPECT_EQ(c[1].spheres, 1u);
  EXPECT_NEAR(c[1].depth_m, 0.0, 1e-9);
  EXPECT_TRUE(c[1].position_m.isApprox(Eigen::Vector3d(0, 0, -0.05), 1e-9)) << "grazing: the surface point itself";
  EXPECT_TRUE(c[1].normal.isApprox(Eigen::Vector3d(0, 0, -1), 1e-9));
  // Patches split when the surface points are farther apart than the patch radius.
  TruthConfig tight;
  tight.patch_radius_m = 0.005;
  EXPECT_EQ(true_contacts(spheres({{0.056, 0.0, 0, 0.01}, {0.058, 0.01, 0, 0.01}}), box, tight).size(), 2u);
  EXPECT_TRUE(true_contacts(spheres({{0.3, 0, 0, 0.01}}), box).empty());
}

}  // namespace
}  // namespace contactfuse
