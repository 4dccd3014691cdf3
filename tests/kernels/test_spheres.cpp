#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "geometry/spheres.hpp"
#include "test_util.hpp"

namespace contactfuse::kernels {
namespace {

struct Model {
  std::vector<double> cx, cy, cz, r;
  SphereSpans spans() const { return {cx, cy, cz, r}; }
  void add(double x, double y, double z, double radius) {
    cx.push_back(x), cy.push_back(y), cz.push_back(z), r.push_back(radius);
  }
};

/// A hand-sized model: a palm of overlapping spheres and three fingers of chained ones.
Model hand() {
  Model m;
  for (int i = 0; i < 4; ++i) m.add(0.02 * i, 0.0, 0.0, 0.03);
  for (int f = 0; f < 3; ++f)
    for (int k = 0; k < 6; ++k) m.add(0.02 * f, 0.03 + 0.015 * k, 0.01 * f, 0.009);
  return m;
}

double naive_distance(const Model& m, double x, double y, double z) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < m.r.size(); ++j)
    best = std::min(best, std::hypot(x - m.cx[j], y - m.cy[j], z - m.cz[j]) - m.r[j]);
  return best;
}

TEST(Spheres, SignedDistanceMatchesANaiveLoopOnRandomPoints) {
  const Model m = hand();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.08, 0.16);
  std::vector<double> x(50000), y(50000), z(50000), d(50000), d1(50000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = u(rng), y[i] = u(rng), z[i] = u(rng) * 0.5;
  test::in_arena(2, [&] { signed_distance_to_spheres(m.spans(), {x, y, z}, d); });
  test::in_arena(1, [&] { signed_distance_to_spheres(m.spans(), {x, y, z}, d1); });
  std::size_t inside = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_NEAR(d[i], naive_distance(m, x[i], y[i], z[i]), 1e-12) << i;
    ASSERT_EQ(d[i], d1[i]) << "thread count changed a distance at " << i;
    inside += d[i] < 0;
  }
  EXPECT_GT(inside, 100u) << "the points must cover the inside too";
}

TEST(Spheres, ClassifiesInsideSurfaceAndOutsideAsEq410Needs) {
  Model m;
  m.add(0, 0, 0, 0.01);
  m.add(0.015, 0, 0, 0.01);
  const std::vector<double> x{0.0, 0.01, 0.0, 0.0, 0.025, 0.0251, 0.0075}, y{0, 0, 0.0105, 0.03, 0, 0, 0}, z(7, 0.0);
  std::vector<SurfaceClass> c(x.size());
  classify_against_spheres(m.spans(), {x, y, z}, 0.001, c);
  const std::vector<SurfaceClass> want{SurfaceClass::kInside,  SurfaceClass::kInside,  SurfaceClass::kSurface,
                                       SurfaceClass::kOutside, SurfaceClass::kSurface, SurfaceClass::kSurface,
                                       SurfaceClass::kInside};
  EXPECT_EQ(c, want);
  std::vector<SurfaceClass> none(1);
  classify_against_spheres(Model{}.spans(),
                           {std::vector<double>{0.0}, std::vector<double>{0.0}, std::vector<double>{0.0}}, 0.001, none);
  EXPECT_EQ(none[0], SurfaceClass::kOutside) << "no spheres: everything is outside";
}

TEST(Spheres, BoundingBoxGrowsByTheMargin) {
  Model m;
  m.add(0, 0, 0, 0.01);
  m.add(0.1, -0.02, 0.05, 0.02);
  const Box b = bounding_box_of_spheres(m.spans(), 0.005);
  EXPECT_DOUBLE_EQ(b.min[0], -0.015);
  EXPECT_DOUBLE_EQ(b.max[0], 0.125);
  EXPECT_DOUBLE_EQ(b.min[1], -0.045);
  EXPECT_DOUBLE_EQ(b.max[2], 0.075);
  EXPECT_TRUE(bounding_box_of_spheres(Model{}.spans(), 0.01).empty());
}

TEST(Spheres, SurfaceSamplesLieOnTheUnionsSurface) {
  const Model m = hand();
  std::vector<double> x, y, z;
  sample_sphere_surfaces(m.spans(), 0.002, x, y, z);
  ASSERT_GT(x.size(), 1000u);
  std::vector<double> d(x.size());
  signed_distance_to_spheres(m.spans(), {x, y, z}, d);
  for (std::size_t i = 0; i < x.size(); ++i) ASSERT_NEAR(d[i], 0.0, 1e-12) << "sample " << i << " is off the surface";
  // One isolated sphere: about area / spacing² samples.
  Model one;
  one.add(0, 0, 0, 0.05);
  x.clear(), y.clear(), z.clear();
  sample_sphere_surfaces(one.spans(), 0.005, x, y, z);
  EXPECT_EQ(x.size(), static_cast<std::size_t>(std::ceil(4 * M_PI * 0.05 * 0.05 / (0.005 * 0.005))));
}

}  // namespace
}  // namespace contactfuse::kernels
