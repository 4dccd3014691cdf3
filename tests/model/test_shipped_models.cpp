// The shipped robot (data/robot) and test objects (data/objects) load, and their geometry is what
// data/make_robot.py says it is.
#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/scene.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "geometry/spheres.hpp"

namespace contactfuse {
namespace {

const std::string kRobot = CONTACTFUSE_DATA_DIR "/robot";
const std::string kObjects = CONTACTFUSE_DATA_DIR "/objects";

TEST(ShippedRobot, LoadsWithSpheresAndSensors) {
  RobotModel robot = RobotModel::from_urdf_file(kRobot + "/robot.urdf");
  robot.load_sphere_yaml(kRobot + "/spheres.yml");
  const SensorModel sensors = SensorModel::from_yaml_file(kRobot + "/sensors.yml", robot);
  int arm = 0;
  for (const RobotJoint& j : robot.joints())
    arm += j.name.rfind("arm_joint_", 0) == 0 && j.type == JointType::kRevolute;
  EXPECT_EQ(arm, 7) << "a 7-DoF arm";
  EXPECT_GT(robot.sphere_count(), 50u);
  EXPECT_EQ(robot.links()[static_cast<std::size_t>(sensors.force_torque_link)].name, "ft_sensor_link");
  ASSERT_EQ(sensors.pads.size(), 4u);
  ASSERT_TRUE(sensors.camera);
  EXPECT_EQ(sensors.compliant_joints.size(), 3u);

  // All joints at zero: the arm stands straight up, the palm 1.615 m above the base.
  std::vector<std::string> report;
  const LinkPoses poses = robot.forward_kinematics({}, &report);
  EXPECT_FALSE(report.empty()) << "every movable joint is reported missing";
  EXPECT_NEAR(poses[static_cast<std::size_t>(robot.link_index("palm_link"))].translation().z(), 1.615, 1e-12);

  // Each fingertip pad's centre lies on its link's sphere surface, at any finger pose.
  const LinkPoses bent = robot.forward_kinematics({{"finger_1_proximal_joint", 0.8}, {"finger_1_distal_joint", 0.4}});
  for (const TactilePad& pad : sensors.pads) {
    if (pad.id == "palm") continue;
    SphereCloud link_spheres;
    robot.spheres_in_root(bent, {robot.links()[static_cast<std::size_t>(pad.link)].name}, link_spheres);
    const Eigen::Vector3d centre = bent[static_cast<std::size_t>(pad.link)] * pad.origin.translation();
    const std::vector<double> x{centre.x()}, y{centre.y()}, z{centre.z()};
    std::vector<double> d(1);
    kernels::signed_distance_to_spheres({link_spheres.cx, link_spheres.cy, link_spheres.cz, link_spheres.r}, {x, y, z},
                                        d);
    EXPECT_NEAR(d[0], 0.0, 1e-9) << pad.id;
  }
}

TEST(ShippedObjects, MeshesHaveTheirSizesAndCastRays) {
  const auto extent = [](const TriangleMesh& m) {
    Eigen::Vector3d lo = m.vertices[0], hi = m.vertices[0];
    for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    return Eigen::Vector3d(hi - lo);
  };
  const TriangleMesh box = TriangleMesh::load_obj(kObjects + "/box.obj");
  const TriangleMesh can = TriangleMesh::load_obj(kObjects + "/cylinder.obj");
  const TriangleMesh sprayer = TriangleMesh::load_obj(kObjects + "/sprayer.obj");
  EXPECT_TRUE(extent(box).isApprox(Eigen::Vector3d(0.06, 0.16, 0.22), 1e-6));
  EXPECT_NEAR(extent(can).x(), 0.07, 1e-4);
  EXPECT_NEAR(extent(can).z(), 0.12, 1e-6);
  EXPECT_NEAR(extent(sprayer).z(), 0.26, 1e-6);

  Scene scene;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(Eigen::Vector3d(0.6, 0.1, 0.75));  // on a table 75 cm high
  scene.add_mesh("box", box, pose);
  scene.add_table_plane(0.75, 1.0);
  scene.commit();
  const std::vector<double> ox{0.6}, oy{0.1}, oz{2.0}, dx{0.0}, dy{0.0}, dz{-1.0};
  RayHits hits;
  scene.cast_rays({ox, oy, oz, dx, dy, dz}, hits);
  EXPECT_NEAR(hits.t[0], 2.0 - 0.97, 1e-6) << "the box's top is at 0.75 + 0.22 m";
}

TEST(ShippedObjects, UnreadableOrEmptyMeshesNameTheFile) {
  EXPECT_THROW(TriangleMesh::load_obj("/nonexistent/mesh.obj"), SceneError);
  const auto path = (std::filesystem::temp_directory_path() / "contactfuse_no_faces.obj").string();
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\n";
  try {
    (void)TriangleMesh::load_obj(path);
    ADD_FAILURE() << "a mesh with no faces loaded";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), "mesh '" + path + "' has no faces");
  }
}

// Object meshes as they come: STL, PLY and DAE through Assimp; an empty file or a Git LFS pointer (a
// repository cloned without LFS) named as such rather than "no faces" or a parse error.
TEST(Meshes, StlPlyAndDaeLoadThroughAssimp) {
  const auto dir = std::filesystem::temp_directory_path() / "contactfuse_meshes";
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream((dir / name).string(), std::ios::binary) << text;
    return (dir / name).string();
  };
  // One triangle of a 0.1 m square, in each format.
  const TriangleMesh stl = TriangleMesh::load(write("tri.STL", R"(solid t
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 0.1 0 0
  vertex 0 0.1 0
 endloop
endfacet
endsolid t
)"));
  ASSERT_EQ(stl.triangles.size(), 1u);
  ASSERT_EQ(stl.vertices.size(), 3u);
  double max_x = 0;
  for (const auto& v : stl.vertices) max_x = std::max(max_x, v.x());
  EXPECT_NEAR(max_x, 0.1, 1e-7);
  const TriangleMesh ply = TriangleMesh::load(write("quad.ply", R"(ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 1
property list uchar int vertex_indices
end_header
0 0 0
0.1 0 0
0.1 0.1 0
0 0.1 0
4 0 1 2 3
)"));
  EXPECT_EQ(ply.triangles.size(), 2u);  // the quad triangulated
  // A COLLADA file in millimetres: the unit is applied, so the mesh comes out in metres.
  const TriangleMesh dae = TriangleMesh::load(write("tri.dae", R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="millimeter" meter="0.001"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 100 0 0 0 100 0</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)"));
  ASSERT_EQ(dae.triangles.size(), 1u);
  double extent = 0;
  for (const auto& v : dae.vertices) extent = std::max(extent, v.norm());
  EXPECT_NEAR(extent, 0.1, 1e-6) << "the file's millimetres were not turned into metres";

  const auto message = [](const std::string& path) {
    try {
      (void)TriangleMesh::load(path);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string lfs = write("arm.stl", "version https://git-lfs.github.com/spec/v1\noid sha256:4d7a\nsize 1234\n");
  EXPECT_EQ(message(lfs), "mesh '" + lfs + "' is a Git LFS pointer, not the mesh: fetch it (git lfs pull) first");
  const std::string empty = write("empty.obj", "");
  EXPECT_EQ(message(empty), "mesh '" + empty + "' is an empty file (0 bytes)");
  const std::string gltf = write("part.gltf", "{}");
  EXPECT_NE(message(gltf).find("the format '.gltf' is not read"), std::string::npos)
      << message(gltf);  // would open its .bin
  const std::string junk = write("junk.stl", "this is not an STL file at all, nor anything else\n");
  EXPECT_EQ(message(junk).rfind("cannot read mesh '" + junk + "': ", 0), 0u) << message(junk);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace contactfuse
