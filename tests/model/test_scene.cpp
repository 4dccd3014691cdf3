#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <sys/stat.h>

#include <gtest/gtest.h>

#include "contactfuse/model/scene.hpp"
#include "test_util.hpp"

namespace contactfuse {
namespace {

// A 0.1 × 0.1 × 0.2 m box standing on a table at z = 0, centred at x = 0.5.
Scene box_on_table() {
  Scene scene;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(Eigen::Vector3d(0.5, 0.0, 0.1));
  EXPECT_EQ(scene.add_mesh("box", TriangleMesh::box({0.1, 0.1, 0.2}), pose), 0);
  EXPECT_EQ(scene.add_table_plane(0.0, 2.0), 1);
  scene.commit();
  return scene;
}

TEST(Scene, RaysHitTheBoxAndTableAtAnalyticPoints) {
  const Scene scene = box_on_table();
  const std::vector<double> ox{0, 0, 0, 0.2, 0}, oy{0, 0, 0, 0, 0}, oz{0.1, 0.1, 0.1, 1, 1};
  const std::vector<double> dx{1, 2, 0, 0, 0.5}, dy{0, 0, 1, 0, 0}, dz{0, 0, 0, -1, -0.8};
  RayHits hits;
  scene.cast_rays({ox, oy, oz, dx, dy, dz}, hits);
  EXPECT_NEAR(hits.t[0], 0.45, 1e-6);  // the box's −x face
  EXPECT_EQ(hits.geometry[0], 0);
  EXPECT_NEAR(hits.t[1], 0.225, 1e-6) << "t is in units of the direction given";
  EXPECT_EQ(hits.geometry[2], -1);
  EXPECT_TRUE(std::isinf(hits.t[2]));
  EXPECT_NEAR(hits.t[3], 1.0, 1e-6);  // straight down onto the table
  EXPECT_EQ(scene.geometry_name(hits.geometry[3]), "table");
  EXPECT_NEAR(hits.t[4], 1.0, 1e-6);  // a camera ray onto the centre of the box's top
  EXPECT_EQ(hits.geometry[4], 0);
  RayHits limited;
  scene.cast_rays({ox, oy, oz, dx, dy, dz, 0.4}, limited);
  EXPECT_EQ(limited.geometry[0], -1) << "t_max stops the ray before the box";
}

TEST(Scene, RemembersTheHighestTablePlane) {
  Scene none;
  none.add_mesh("box", TriangleMesh::box({0.1, 0.1, 0.1}), Eigen::Isometry3d::Identity());
  EXPECT_FALSE(none.table_height_m().has_value()) << "a box is not a table";
  const Scene one = box_on_table();
  ASSERT_TRUE(one.table_height_m().has_value());
  EXPECT_DOUBLE_EQ(*one.table_height_m(), 0.0);
  Scene two;
  two.add_table_plane(0.7, 1.0);
  two.add_table_plane(-0.2, 1.0);
  EXPECT_DOUBLE_EQ(*two.table_height_m(), 0.7);
}

TEST(Scene, PacketsOfSixteenGiveEachRayItsOwnAnswerWhateverItsNeighbours) {
  // 101 rays (six packets of 16 and a tail of 5 cast one at a time): straight down onto the box's
  // top or the table beside it, in an order that mixes both in every packet. Each ray's answer
  // must be the analytic one, and the same when it is cast alone or beside other rays.
  const Scene scene = box_on_table();
  std::vector<double> ox, oy, oz, dx, dy, dz;
  for (int i = 0; i < 101; ++i) {
    const bool on_box = (i * 7) % 3 != 0;
    ox.push_back(on_box ? 0.46 + 0.0008 * i : 0.2 - 0.001 * i), oy.push_back(0.0004 * i), oz.push_back(1.0);
    dx.push_back(0), dy.push_back(0), dz.push_back(-1);
  }
  RayHits all;
  scene.cast_rays({ox, oy, oz, dx, dy, dz}, all);
  ASSERT_EQ(all.t.size(), 101u);
  for (std::size_t i = 0; i < 101; ++i) {
    const bool on_box = (i * 7) % 3 != 0;
    EXPECT_EQ(all.geometry[i], on_box ? 0 : 1) << i;
    EXPECT_NEAR(all.t[i], on_box ? 0.8 : 1.0, 1e-6) << i;
    RayHits alone;
    scene.cast_rays({std::span(ox).subspan(i, 1), std::span(oy).subspan(i, 1), std::span(oz).subspan(i, 1),
                     std::span(dx).subspan(i, 1), std::span(dy).subspan(i, 1), std::span(dz).subspan(i, 1)},
                    alone);
    EXPECT_EQ(alone.t[0], all.t[i]) << i;
    EXPECT_EQ(alone.geometry[0], all.geometry[i]) << i;
  }
  RayHits none;
  scene.cast_rays({std::span<const double>{}, {}, {}, {}, {}, {}}, none);
  EXPECT_TRUE(none.t.empty());
}

TEST(Scene, ClosestPointsAreExactAndRespectTheRadius) {
  const Scene scene = box_on_table();
  const std::vector<double> x{0.5, 0.5, 0.3, 3.0}, y{0, 0, 0, 3.0}, z{0.5, 0.1, 0.1, 3.0};
  ClosestPoints out;
  scene.closest_points(x, y, z, 1.0, out);
  EXPECT_NEAR(out.distance[0], 0.3, 1e-12);  // above the box: its top
  EXPECT_NEAR(out.z[0], 0.2, 1e-12);
  EXPECT_EQ(out.geometry[0], 0);
  EXPECT_NEAR(out.distance[1], 0.05, 1e-12) << "inside the box: the nearest face";
  EXPECT_NEAR(out.distance[2], 0.1, 1e-12);  // 0.15 to the box, 0.1 down to the table
  EXPECT_EQ(scene.geometry_name(out.geometry[2]), "table");
  EXPECT_EQ(out.geometry[3], -1) << "nothing within 1 m";
  EXPECT_TRUE(std::isnan(out.x[3]));
}

TEST(Scene, BatchesGiveTheSameAnswerWithOneAndTwoThreads) {
  const Scene scene = box_on_table();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> ox(20000, 0.0), oy(20000, 0.0), oz(20000, 1.0), dx, dy, dz;
  for (int i = 0; i < 20000; ++i) dx.push_back(u(rng)), dy.push_back(u(rng)), dz.push_back(-1.0);
  RayHits one, two;
  test::in_arena(1, [&] { scene.cast_rays({ox, oy, oz, dx, dy, dz}, one); });
  test::in_arena(2, [&] { scene.cast_rays({ox, oy, oz, dx, dy, dz}, two); });
  EXPECT_EQ(one.t, two.t);
  EXPECT_EQ(one.geometry, two.geometry);
  EXPECT_GT(std::count(one.geometry.begin(), one.geometry.end(), 0), 10) << "some rays must hit the box";
}

TEST(Scene, DegenerateTrianglesNeverGiveNaN) {
  TriangleMesh mesh = TriangleMesh::box({0.1, 0.1, 0.1});
  mesh.triangles.push_back({0, 0, 1});  // repeated vertex, as exported meshes often have
  mesh.triangles.push_back({2, 2, 2});
  Scene scene;
  scene.add_mesh("box", mesh, Eigen::Isometry3d::Identity());
  scene.commit();
  const std::vector<double> x{0.2, -0.06, 0.0}, y{0.0, -0.06, 0.2}, z{0.0, -0.06, 0.0};
  ClosestPoints out;
  scene.closest_points(x, y, z, 1.0, out);
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_TRUE(std::isfinite(out.distance[i])) << i;
    EXPECT_TRUE(std::isfinite(out.x[i]) && std::isfinite(out.y[i]) && std::isfinite(out.z[i])) << i;
  }
  EXPECT_NEAR(out.distance[0], 0.15, 1e-12);
  EXPECT_NEAR(out.distance[1], std::sqrt(3 * 0.01 * 0.01), 1e-12);
}

TEST(Scene, BadMeshesAndEarlyQueriesAreClearErrors) {
  Scene scene;
  const auto message = [&](auto&& f) {
    try {
      f();
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([&] { scene.add_mesh("empty", TriangleMesh{}, Eigen::Isometry3d::Identity()); }),
            "mesh 'empty' has no faces");
  TriangleMesh bad = TriangleMesh::box({1, 1, 1});
  bad.triangles[3][1] = 8;
  EXPECT_EQ(message([&] { scene.add_mesh("bad", bad, Eigen::Isometry3d::Identity()); }),
            "mesh 'bad': triangle 3 uses vertex 8 of 8");
  TriangleMesh nan = TriangleMesh::box({1, 1, 1});
  nan.vertices[0].x() = std::nan("");
  EXPECT_NE(message([&] { scene.add_mesh("nan", nan, Eigen::Isometry3d::Identity()); }).find("NaN"), std::string::npos);
  RayHits hits;
  const std::vector<double> v{0.0};
  EXPECT_EQ(message([&] { scene.cast_rays({v, v, v, v, v, v}, hits); }), "cast_rays before commit()");
  EXPECT_EQ(scene.geometry_count(), 0u) << "rejected meshes are not added";
}

TEST(TriangleMesh, LoadObjChecksThePathIsARegularFileBeforeOpeningIt) {
  const auto dir = std::filesystem::temp_directory_path() / "contactfuse_test_mesh_paths";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto error_for = [](const std::string& path) {
    try {
      (void)TriangleMesh::load_obj(path);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("(loaded)");
  };
  const std::string fifo = (dir / "fifo.obj").string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // /dev/zero used to be read until memory ran out, and opening the FIFO blocked for ever.
  EXPECT_EQ(error_for("/dev/zero"), "cannot read mesh '/dev/zero': it does not exist or is not a regular file");
  EXPECT_EQ(error_for(fifo), "cannot read mesh '" + fifo + "': it does not exist or is not a regular file");
  EXPECT_NE(error_for(dir.string()).find("not a regular file"), std::string::npos) << "a directory";
  EXPECT_NE(error_for((dir / "missing.obj").string()).find("does not exist"), std::string::npos);
  // Symlinks are followed: to a FIFO is refused, to a good file loads.
  const auto triangle = dir / "triangle.obj";
  std::ofstream(triangle) << "mtllib fifo.obj\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  std::filesystem::create_symlink(fifo, dir / "to_fifo.obj");
  std::filesystem::create_symlink(triangle, dir / "to_triangle.obj");
  EXPECT_NE(error_for((dir / "to_fifo.obj").string()).find("not a regular file"), std::string::npos);
  // ... and the mtllib line naming the FIFO is not followed (materials are not used).
  const TriangleMesh mesh = TriangleMesh::load_obj((dir / "to_triangle.obj").string());
  EXPECT_EQ(mesh.vertices.size(), 3u);
  EXPECT_EQ(mesh.triangles.size(), 1u);
  // A file beyond the size limit is refused unread (sparse: it takes no space).
  const auto big = dir / "big.obj";
  std::ofstream(big).close();
  std::filesystem::resize_file(big, (std::uintmax_t{256} << 20) + 1);
  EXPECT_EQ(error_for(big.string()),
            "cannot read mesh '" + big.string() + "': 268435457 bytes is more than the 256 MiB limit");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace contactfuse

namespace contactfuse {
namespace {

// Embree asserts on rays with a component beyond ±1.844e18 (Debian's build keeps its asserts): a
// hostile point or joint value once aborted the process there (found by fuzz_pipeline). Refused
// instead, and such a query point is near nothing.
TEST(SceneRays, RaysThatAreNotFiniteInFloatAreRefusedNotCast) {
  Scene scene;
  scene.add_mesh("box", TriangleMesh::box({0.1, 0.1, 0.1}), Eigen::Isometry3d::Identity());
  scene.commit();
  RayHits hits;
  for (const double bad :
       {1e19, 1e300, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    const std::vector<double> ox{0.0, bad}, zero{0.0, 0.0}, dx{1.0, 1.0};
    EXPECT_THROW(scene.cast_rays({ox, zero, zero, dx, zero, zero}, hits), SceneError) << bad;
    const std::vector<double> bad_dx{bad, 0.0}, dy{0.0, 1.0};
    EXPECT_THROW(scene.cast_rays({zero, zero, zero, bad_dx, dy, zero}, hits), SceneError) << bad;
  }
  const std::vector<double> o{-1.0}, z{0.0}, d{0.0};
  EXPECT_THROW(scene.cast_rays({o, z, z, d, z, z}, hits), SceneError);  // zero direction
  const std::vector<double> one{1.0};
  scene.cast_rays({o, z, z, one, z, z}, hits);  // a good ray still hits the box
  ASSERT_EQ(hits.geometry.size(), 1u);
  EXPECT_EQ(hits.geometry[0], 0);
  ClosestPoints near;
  const std::vector<double> far{1e19, 0.05};
  const std::vector<double> zz{0.0, 0.0};
  scene.closest_points(far, zz, zz, 1.0, near);
  EXPECT_EQ(near.geometry[0], -1);
  EXPECT_EQ(near.geometry[1], 0);
}

}  // namespace
}  // namespace contactfuse
