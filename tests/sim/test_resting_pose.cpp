// Resting poses of analytic shapes (a box, cylinders standing and lying, tetrahedra), the shipped
// objects (already resting: only the centring), the errors, and the experiment on a user's OBJ given
// in an arbitrary pose.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "contactfuse/sim/experiment_runner.hpp"
#include "contactfuse/sim/resting_pose.hpp"

namespace contactfuse {
namespace {

TriangleMesh transformed(TriangleMesh m, const Eigen::Isometry3d& pose) {
  for (Eigen::Vector3d& v : m.vertices) v = pose * v;
  return m;
}

Eigen::Isometry3d arbitrary_pose() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()) *
                   Eigen::AngleAxisd(-1.9, Eigen::Vector3d(-2, 1, 0.5).normalized()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.4, -1.2, 0.8);
  return pose;
}

/// The mesh in its resting pose: everything on or above z = 0, centre of mass over the origin; returns
/// how many vertices touch the table.
int check_rests(const TriangleMesh& mesh, const RestingPose& rest) {
  const Eigen::Vector3d c = rest.pose * rest.centre_of_mass_m;
  EXPECT_NEAR(c.x(), 0.0, 1e-12);
  EXPECT_NEAR(c.y(), 0.0, 1e-12);
  EXPECT_NEAR(c.z(), rest.com_height_m, 1e-12);
  double lowest = 1e9;
  int on_table = 0;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    const double z = (rest.pose * v).z();
    lowest = std::min(lowest, z);
    on_table += std::abs(z) < 1e-9;
  }
  EXPECT_NEAR(lowest, 0.0, 1e-12);
  EXPECT_NEAR((rest.pose.linear() * rest.facet_normal - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
  return on_table;
}

TriangleMesh cylinder(double radius, double height, int segments = 32) {
  TriangleMesh m;
  for (int ring = 0; ring < 2; ++ring)
    for (int k = 0; k < segments; ++k) {
      const double a = 2 * M_PI * k / segments;
      m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), ring * height);
    }
  m.vertices.emplace_back(0, 0, 0), m.vertices.emplace_back(0, 0, height);
  const int bottom = 2 * segments, top = bottom + 1;
  for (int k = 0; k < segments; ++k) {
    const int k2 = (k + 1) % segments;
    m.triangles.emplace_back(k, k2, segments + k2), m.triangles.emplace_back(k, segments + k2, segments + k);
    m.triangles.emplace_back(bottom, k2, k), m.triangles.emplace_back(top, segments + k, segments + k2);
  }
  return m;
}

TriangleMesh tetrahedron(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                         const Eigen::Vector3d& d) {
  TriangleMesh m;
  m.vertices = {a, b, c, d};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};  // outward for d above the ccw base a, b, c
  return m;
}

TEST(RestingPose, ABoxGivenRotatedAndOffsetLiesFlatOnItsLargestFace) {
  const TriangleMesh box = transformed(TriangleMesh::box({0.06, 0.16, 0.22}), arbitrary_pose());
  const RestingPose lowest = resting_pose(box, "box", RestingRule::kLowestCentreOfMass);
  EXPECT_EQ(check_rests(box, lowest), 4) << "a face on the table";
  EXPECT_NEAR(lowest.com_height_m, 0.03, 1e-12) << "the 16 x 22 cm face down";
  EXPECT_NEAR(std::abs(lowest.facet_normal.dot(arbitrary_pose().linear() * Eigen::Vector3d::UnitX())), 1.0, 1e-12);
  EXPECT_TRUE(lowest.volume_centroid);
  EXPECT_TRUE(lowest.note.empty());
  EXPECT_EQ(lowest.facets, 6u);
  EXPECT_EQ(lowest.stable_facets, 6u);
  EXPECT_NEAR(lowest.stability_margin_m, 0.08, 1e-12);
  // Settling keeps the face that was nearest the mesh's −z: it is stable, so no topple.
  const RestingPose settle = resting_pose(box, "box");
  EXPECT_EQ(check_rests(box, settle), 4);
  EXPECT_EQ(settle.topples, 0);
  double nearest_down = 1.0;
  for (const Eigen::Vector3d axis : {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()})
    for (const double sign : {-1.0, 1.0})
      nearest_down = std::min(nearest_down, (sign * (arbitrary_pose().linear() * axis)).z());
  EXPECT_NEAR(settle.facet_normal.z(), nearest_down, 1e-12);
}

TEST(RestingPose, ACylinderLiesOrStandsByTheRule) {
  // Lowest centre of mass: a tall can lies on its side (r cos(π/32) < h / 2), a squat one stands.
  const TriangleMesh tall = cylinder(0.035, 0.12), squat = cylinder(0.05, 0.04);
  const RestingPose lying = resting_pose(tall, "tall", RestingRule::kLowestCentreOfMass);
  EXPECT_EQ(check_rests(tall, lying), 4) << "one side strip on the table";
  EXPECT_NEAR(lying.com_height_m, 0.035 * std::cos(M_PI / 32), 1e-9);
  EXPECT_NEAR(lying.facet_normal.z(), 0.0, 1e-12);
  const RestingPose standing = resting_pose(squat, "squat", RestingRule::kLowestCentreOfMass);
  EXPECT_NEAR(standing.com_height_m, 0.02, 1e-12);
  EXPECT_NEAR(std::abs(standing.facet_normal.z()), 1.0, 1e-12);
  // Settling: the tall can stays standing as given, and stays lying when given lying.
  const RestingPose as_given = resting_pose(tall, "tall");
  EXPECT_TRUE(as_given.pose.linear().isIdentity(1e-12));
  EXPECT_NEAR(as_given.com_height_m, 0.06, 1e-12);
  Eigen::Isometry3d on_side = Eigen::Isometry3d::Identity();
  on_side.linear() = Eigen::AngleAxisd(M_PI / 2 + 0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const TriangleMesh tipped = transformed(tall, on_side);
  const RestingPose settled = resting_pose(tipped, "tipped");
  EXPECT_EQ(check_rests(tipped, settled), 4);
  EXPECT_NEAR(settled.com_height_m, lying.com_height_m, 1e-9);
}

TEST(RestingPose, ATetrahedronRestsOnAStableFaceAndTopplesOffAnUnstableOne) {
  const double s = 0.1;
  const TriangleMesh corner = tetrahedron({0, 0, 0}, {s, 0, 0}, {0, s, 0}, {0, 0, s});
  const RestingPose given = resting_pose(corner, "corner");
  EXPECT_EQ(check_rests(corner, given), 3);
  EXPECT_NEAR((given.centre_of_mass_m - Eigen::Vector3d::Constant(s / 4)).norm(), 0.0, 1e-15) << "the vertex mean";
  EXPECT_TRUE(given.pose.linear().isIdentity(1e-12)) << "it rests on its base as given";
  EXPECT_NEAR((given.pose.translation() - Eigen::Vector3d(-s / 4, -s / 4, 0)).norm(), 0.0, 1e-15);
  const RestingPose lowest = resting_pose(corner, "corner", RestingRule::kLowestCentreOfMass);
  EXPECT_NEAR(lowest.com_height_m, s / 4 / std::sqrt(3.0), 1e-12) << "the slanted face";
  // A leaning tetrahedron: its centre of mass is beyond its base, so set down as given it topples.
  const TriangleMesh leaning = tetrahedron({0, 0, 0}, {s, 0, 0}, {0, s, 0}, {5 * s, 0, s / 2});
  const RestingPose toppled = resting_pose(leaning, "leaning");
  EXPECT_GE(toppled.topples, 1);
  EXPECT_EQ(check_rests(leaning, toppled), 3);
  EXPECT_LT(toppled.com_height_m, s / 8) << "lower than on the base it was given on";
  EXPECT_GT(toppled.stability_margin_m, 0.0);
  EXPECT_EQ(toppled.facets, 4u);
}

TEST(RestingPose, ShippedObjectsAlreadyRestCentred) {
  for (const char* name : {"box", "cylinder", "sprayer"}) {
    const std::string path = std::string(CONTACTFUSE_DATA_DIR "/objects/") + name + ".obj";
    const TriangleMesh mesh = TriangleMesh::load_obj(path);
    const RestingPose rest = resting_pose(mesh, path);
    EXPECT_TRUE(rest.pose.linear().isIdentity(0.0)) << name;
    EXPECT_LT(rest.pose.translation().norm(), 1e-6)
        << name << ": the reference point is the centre of mass in x-y (vertices to 10 µm)";
    EXPECT_EQ(rest.topples, 0) << name;
    EXPECT_TRUE(rest.volume_centroid) << name;
    check_rests(mesh, rest);
  }
}

TEST(RestingPose, OpenMeshesUseTheAreaCentroidAndBadMeshesAreErrorsNamingThem) {
  TriangleMesh open = TriangleMesh::box({0.1, 0.1, 0.1});
  open.triangles.pop_back();
  const RestingPose rest = resting_pose(open, "open.obj");
  EXPECT_FALSE(rest.volume_centroid);
  EXPECT_NE(rest.note.find("open.obj"), std::string::npos);
  EXPECT_NE(rest.note.find("area centroid"), std::string::npos);
  check_rests(open, rest);

  const auto message = [](const TriangleMesh& m) {
    try {
      (void)resting_pose(m, "bad.obj");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  TriangleMesh nan = TriangleMesh::box({0.1, 0.1, 0.1});
  nan.vertices[3].y() = std::nan("");
  EXPECT_NE(message(nan).find("'bad.obj'"), std::string::npos);
  EXPECT_NE(message(nan).find("NaN"), std::string::npos);
  EXPECT_NE(message(TriangleMesh{}).find("empty"), std::string::npos);
  EXPECT_NE(message(TriangleMesh::box({0.1, 0.1, 0.0})).find("flat"), std::string::npos);
  TriangleMesh out_of_range = TriangleMesh::box({0.1, 0.1, 0.1});
  out_of_range.triangles[0][1] = 99;
  EXPECT_NE(message(out_of_range).find("vertex 99"), std::string::npos);
}

void write_obj(const TriangleMesh& mesh, const std::string& path) {
  std::ofstream out(path);
  out.precision(17);
  for (const Eigen::Vector3d& v : mesh.vertices) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const Eigen::Vector3i& t : mesh.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

TEST(RestingPose, TheExperimentTouchesAUserMeshGivenInAnArbitraryPose) {
  // The same box twice, under the same name: in an arbitrary pose, and already in that pose's resting
  // pose. The experiment must touch and score both alike (the logs differ only in the file frame's pose).
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "contactfuse_resting_pose_test";
  std::filesystem::create_directories(dir / "given");
  std::filesystem::create_directories(dir / "resting");
  const TriangleMesh box = transformed(TriangleMesh::box({0.06, 0.16, 0.22}), arbitrary_pose());
  const RestingPose rest = resting_pose(box, "box");
  write_obj(box, (dir / "given" / "box.obj").string());
  write_obj(transformed(box, rest.pose), (dir / "resting" / "box.obj").string());
  const RobotDescription model = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  ExperimentConfig config;
  config.touches_per_object = 1;
  config.threads = 1;
  config.configurations = {{"Force", {"force_torque"}}, {"Simulator", {"simulator"}}};
  const ExperimentResult given = run_experiment(model, {{"box", (dir / "given" / "box.obj").string()}}, config);
  const ExperimentResult resting = run_experiment(model, {{"box", (dir / "resting" / "box.obj").string()}}, config);
  ASSERT_EQ(given.resting_poses.size(), 1u);
  EXPECT_FALSE(given.resting_poses[0].pose.linear().isIdentity(1e-3)) << "the file's box is not upright";
  EXPECT_TRUE(resting.resting_poses[0].pose.isApprox(Eigen::Isometry3d::Identity(), 1e-9));
  EXPECT_EQ(given.generator_failures, 0u);
  ASSERT_EQ(given.table.size(), 2u);
  ASSERT_EQ(resting.table.size(), 2u);
  EXPECT_GE(given.table[0].total, 1u);
  for (std::size_t row = 0; row < 2; ++row) {  // the simulator reads the file's mesh at the logged pose
    EXPECT_EQ(given.table[row].total, resting.table[row].total) << row;
    EXPECT_EQ(given.table[row].detected, resting.table[row].detected) << row;
    EXPECT_NEAR(given.table[row].epsilon_cm, resting.table[row].epsilon_cm, 1e-4) << row;
  }
  EXPECT_GT(given.table[0].detected, 0u) << "the wrist sensor sees the push";
  // The log gives the pose of the file's frame: the resting rotation (the touch itself does not rotate).
  const std::string& log = given.logs.at(0).log;
  const Eigen::Quaterniond q(given.resting_poses[0].pose.linear());
  const auto at = log.find("\"orientation\": [");
  ASSERT_NE(at, std::string::npos);
  double x = 0, y = 0, z = 0, w = 0;
  ASSERT_EQ(std::sscanf(log.c_str() + at, "\"orientation\": [%lf, %lf, %lf, %lf]", &x, &y, &z, &w), 4);
  EXPECT_NEAR(std::abs(Eigen::Quaterniond(w, x, y, z).dot(q)), 1.0, 1e-9);
  if (!HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace contactfuse
