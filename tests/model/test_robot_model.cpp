#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "geometry/spheres.hpp"
#include "util/report_once.hpp"

namespace contactfuse {
namespace {

// base --(j1: revolute about z at z = 0.1)--> upper --(j2: prismatic along x, 0.2 out)--> lower
//      --(tip: fixed, 0.05 along x, rotated 90° about y)--> tool
const char* kChain = R"(<?xml version="1.0"?>
<robot name="chain">
  <link name="base"/><link name="upper"/><link name="lower"/><link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="upper"/><child link="lower"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="2 0 0"/>
    <limit lower="0" upper="0.1" effort="1" velocity="1"/>
  </joint>
  <joint name="tip" type="fixed">
    <parent link="lower"/><child link="tool"/>
    <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>)";

/// What f() throws as ModelError, or `none` when it throws nothing.
template <class F>
std::string error_of(F&& f, const char* none = "no error") {
  try {
    f();
  } catch (const ModelError& e) {
    return std::string(e.what());
  }
  return none;
}

/// The ModelError for a URDF given as text, named `name` in messages; "(loaded)" when it loads.
std::string urdf_error(const std::string& text, const std::string& name = "hostile.urdf") {
  return error_of([&] { (void)RobotModel::from_urdf_string(text, name); }, "(loaded)");
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("contactfuse_test_" + name);
  std::ofstream(path) << text;
  return path.string();
}

TEST(RobotModel, ForwardKinematicsMatchesHandComputedPoses) {
  const RobotModel robot = RobotModel::from_urdf_string(kChain);
  EXPECT_EQ(robot.name(), "chain");
  ASSERT_EQ(robot.links().size(), 4u);
  ASSERT_EQ(robot.joints().size(), 3u);
  EXPECT_TRUE(robot.joints()[1].axis.isApprox(Eigen::Vector3d::UnitX())) << "axes are normalised";
  std::vector<std::string> report;
  const LinkPoses poses = robot.forward_kinematics({{"j1", M_PI / 2}, {"j2", 0.04}}, &report);
  EXPECT_TRUE(report.empty());
  // upper: rotated 90° about z at (0, 0, 0.1). lower: 0.2 + 0.04 along upper's x = world y.
  const auto at = [&](const char* link) { return poses[static_cast<std::size_t>(robot.link_index(link))]; };
  EXPECT_TRUE(at("upper").translation().isApprox(Eigen::Vector3d(0, 0, 0.1)));
  EXPECT_TRUE(at("lower").translation().isApprox(Eigen::Vector3d(0, 0.24, 0.1), 1e-12));
  EXPECT_TRUE(at("tool").translation().isApprox(Eigen::Vector3d(0, 0.29, 0.1), 1e-12));
  // tool's z axis: rotated 90° about y (x), then 90° about z: world y.
  EXPECT_TRUE((at("tool").linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
}

TEST(RobotModel, ReportsMissingUnknownClampedAndFixedJoints) {
  const RobotModel robot = RobotModel::from_urdf_string(kChain);
  std::vector<std::string> report;
  const LinkPoses poses = robot.forward_kinematics({{"j2", 0.5}, {"ghost", 1.0}, {"tip", 2.0}}, &report);
  const auto has = [&](const std::string& needle) {
    for (const auto& r : report)
      if (r.find(needle) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has("unknown joint 'ghost'"));
  EXPECT_TRUE(has("joint 'tip' is fixed"));
  EXPECT_TRUE(has("joint 'j1' missing"));
  EXPECT_TRUE(has("joint 'j2' clamped"));
  EXPECT_TRUE(poses[2].translation().isApprox(Eigen::Vector3d(0.3, 0, 0.1), 1e-12)) << "j2 clamped to 0.1";
}

TEST(RobotModel, ReportOnceLetsEachMessageThroughOnce) {
  const RobotModel robot = RobotModel::from_urdf_string(kChain);
  ReportOnce once;
  std::vector<std::string> report;
  (void)robot.forward_kinematics({{"ghost", 1.0}}, &report);
  EXPECT_EQ(once.filter(report).size(), 3u);  // ghost, j1 missing, j2 missing
  report.clear();
  (void)robot.forward_kinematics({{"ghost", 1.0}, {"j1", 0.0}}, &report);
  EXPECT_TRUE(once.filter(report).empty()) << "the next frame repeats nothing";
  report.clear();
  (void)robot.forward_kinematics({{"j1", 9.0}, {"j2", 0.0}}, &report);
  const auto fresh = once.filter(report);
  ASSERT_EQ(fresh.size(), 1u);
  EXPECT_NE(fresh[0].find("clamped"), std::string::npos);
}

std::string fixed_joint(const std::string& name, const std::string& parent, const std::string& child) {
  return "<joint name=\"" + name + "\" type=\"fixed\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/></joint>";
}

TEST(RobotModel, JointsThatDoNotFormATreeAreRejectedNamingTheJoint) {
  // urdfdom accepts these (each has one root); the walk from the root used to go round them for ever.
  const std::string links = "<robot name=\"r\"><link name=\"base\"/><link name=\"a\"/><link name=\"b\"/>";
  const std::string cycle = links + fixed_joint("to_a", "base", "a") + fixed_joint("a_b", "a", "b") +
                            fixed_joint("b_a", "b", "a") + "</robot>";
  EXPECT_NE(
      urdf_error(cycle).find("hostile.urdf: joint 'b_a' leads back to link 'a', which joint 'to_a' already reaches"),
      std::string::npos)
      << urdf_error(cycle);
  const std::string self = links + fixed_joint("to_a", "base", "a") + fixed_joint("to_b", "base", "b") +
                           fixed_joint("a_a", "a", "a") + "</robot>";
  EXPECT_NE(urdf_error(self).find("hostile.urdf: joint 'a_a' has link 'a' as both parent and child"), std::string::npos)
      << urdf_error(self);
  // Two parents without a cycle: not a tree either, and it would list 'c' twice.
  const std::string diamond = links + "<link name=\"c\"/>" + fixed_joint("to_a", "base", "a") +
                              fixed_joint("to_b", "base", "b") + fixed_joint("a_c", "a", "c") +
                              fixed_joint("b_c", "b", "c") + "</robot>";
  EXPECT_NE(urdf_error(diamond).find("joint 'b_c' leads back to link 'c', which joint 'a_c' already reaches"),
            std::string::npos)
      << urdf_error(diamond);
}

TEST(RobotModel, TextThatIsNotUtf8IsRejectedBeforeTheParserReadsIt) {
  // tinyxml stepped past the end of a name whose last character was cut off (a heap overflow under
  // ASan: tests/fuzz/corpus/urdf/cut_utf8_name.urdf); a NUL hid the rest of the file from it.
  const std::string head = "<robot name=\"r\"><link name=\"base\"/><link name=\"fi";
  const std::string cut = head + "\xcc";
  EXPECT_NE(urdf_error(cut).find("hostile.urdf: not UTF-8 text at byte " + std::to_string(head.size()) +
                                 " (a character cut off at the end)"),
            std::string::npos)
      << urdf_error(cut);
  const std::string latin1 = head + "\xe9\"/></robot>";
  EXPECT_NE(urdf_error(latin1).find("not UTF-8 text at byte " + std::to_string(head.size()) + ";"), std::string::npos)
      << urdf_error(latin1);
  for (const std::string bad :
       {"\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "\xe2\x82"})  // overlong, surrogate, > U+10FFFF, short
    EXPECT_NE(urdf_error(head + bad + "\"/></robot>").find("not UTF-8 text at byte " + std::to_string(head.size())),
              std::string::npos)
        << urdf_error(head + bad);
  std::string nul = head + "\"/></robot>";
  nul.insert(10, 1, '\0');
  EXPECT_NE(urdf_error(nul).find("a NUL byte at byte 10"), std::string::npos) << urdf_error(nul);
  // UTF-8 is read: a name in Greek, a comment with a 4-byte character.
  const std::string greek = "<robot name=\"\xce\xb1\"><!-- \xf0\x9f\xa4\x96 --><link name=\"base\"/></robot>";
  EXPECT_EQ(urdf_error(greek), "(loaded)");
}

TEST(RobotModel, DeeplyNestedXmlIsRejectedBeforeTheParserRecursesIntoIt) {
  // tinyxml recurses once an element level: 1e5 levels used to overflow the stack.
  std::string deep = "<robot name=\"r\"><link name=\"base\"/>";
  for (int i = 0; i < 100000; ++i) deep += "<a>";
  for (int i = 0; i < 100000; ++i) deep += "</a>";
  deep += "</robot>";
  EXPECT_NE(urdf_error(deep).find("hostile.urdf: XML elements nested more than 100 deep"), std::string::npos)
      << urdf_error(deep).substr(0, 200);
  std::string unclosed = "<robot name=\"r\">";
  for (int i = 0; i < 100000; ++i) unclosed += "<a b='>'>";
  EXPECT_NE(urdf_error(unclosed).find("nested more than 100 deep"), std::string::npos);
  // What is not an element does not count: comments, CDATA, declarations, self-closing tags, '>' in values.
  std::string shallow = "<?xml version=\"1.0\"?><!DOCTYPE robot><robot name=\"r\"><!-- ";
  for (int i = 0; i < 200; ++i) shallow += "<a>";
  shallow += " --><link name=\"base\"><![CDATA[";
  for (int i = 0; i < 200; ++i) shallow += "<b>";
  shallow += "]]>";
  for (int i = 0; i < 200; ++i) shallow += "<note text=\"a > b\"/>";
  shallow += "</link><link name=\"tip\"/>" + fixed_joint("to_tip", "base", "tip") + "</robot>";
  EXPECT_EQ(urdf_error(shallow), "(loaded)");
}

TEST(RobotModel, LongChainsLoadAndWalkInLinearTime) {
  // 20k links: the name lookups while loading and the subtree walk were quadratic (minutes at this size).
  constexpr int kLinks = 20000;
  std::string xml = "<robot name=\"chain\">";
  for (int i = 0; i < kLinks; ++i) xml += "<link name=\"l" + std::to_string(i) + "\"/>";
  // Names appended, not built by "l" + std::to_string(i): GCC 12 reports that inlined operator+ as a
  // memcpy of 2^63 bytes (-Wstringop-overflow, a false positive).
  const auto name = [](char prefix, int i) { return std::string(1, prefix).append(std::to_string(i)); };
  for (int i = 1; i < kLinks; ++i) xml += fixed_joint(name('j', i), name('l', i - 1), name('l', i));
  xml += "</robot>";
  const RobotModel robot = RobotModel::from_urdf_string(xml);
  ASSERT_EQ(robot.links().size(), static_cast<std::size_t>(kLinks));
  EXPECT_EQ(robot.link_index("l" + std::to_string(kLinks - 1)), kLinks - 1);
  EXPECT_EQ(robot.joint_index("j1"), 0);
  EXPECT_EQ(robot.link_index("nope"), -1);
  EXPECT_EQ(robot.links_in_subtree(0).size(), static_cast<std::size_t>(kLinks));
  const std::vector<std::string> tail = robot.links_in_subtree(kLinks - 3);
  EXPECT_EQ(tail, (std::vector<std::string>{"l" + std::to_string(kLinks - 3), "l" + std::to_string(kLinks - 2),
                                            "l" + std::to_string(kLinks - 1)}));
  EXPECT_TRUE(robot.links_in_subtree(-1).empty());
  EXPECT_TRUE(robot.links_in_subtree(kLinks).empty());
  EXPECT_EQ(robot.forward_kinematics({}).size(), static_cast<std::size_t>(kLinks));
}

// The issue's hostile robot: a 10,000-link chain with 1e6 spheres. A file that large is refused
// before yaml-cpp reads it (its tree took 3.9 GB); a smaller one with too many spheres is refused at
// the first sphere over the limit, naming its line; the spheres loaded before stay.
TEST(RobotModel, SphereModelsAreBoundedInSpheresAndFileSize) {
  constexpr int kLinks = 10000;
  std::string xml = "<robot name=\"chain\">";
  for (int i = 0; i < kLinks; ++i) xml += "<link name=\"l" + std::to_string(i) + "\"/>";
  // Names appended, not built by "l" + std::to_string(i): GCC 12 reports that inlined operator+ as a
  // memcpy of 2^63 bytes (-Wstringop-overflow, a false positive).
  const auto name = [](char prefix, int i) { return std::string(1, prefix).append(std::to_string(i)); };
  for (int i = 1; i < kLinks; ++i) xml += fixed_joint(name('j', i), name('l', i - 1), name('l', i));
  xml += "</robot>";
  RobotModel robot = RobotModel::from_urdf_string(xml);
  const auto spheres = [&](int per_link, int links) {
    std::string text = "collision_spheres:\n";
    for (int i = 0; i < links; ++i) {
      text += "  l" + std::to_string(i) + ":\n";
      for (int k = 0; k < per_link; ++k) text += "    - {center: [0, 0, " + std::to_string(k) + "], radius: 0.01}\n";
    }
    return text;
  };
  robot.load_sphere_yaml(write_temp("few.yml", spheres(1, 3)));
  const std::size_t before = robot.sphere_count();
  ASSERT_EQ(before, 3u);

  const std::string million = write_temp("million.yml", spheres(100, kLinks));  // 1e6 spheres, ≈ 40 MB
  const std::string big = error_of([&] { robot.load_sphere_yaml(million); });
  EXPECT_NE(big.find("bytes is more than the 8 MiB limit"), std::string::npos) << big;
  EXPECT_EQ(robot.sphere_count(), before) << "the spheres loaded before stay";
  std::filesystem::remove(million);

  // 10 spheres on each of the 10,000 links: the limit exactly.
  std::string over = spheres(10, kLinks);
  over += "  extra:\n    - {center: [0, 0, 0], radius: 0.01}\n";  // a link the URDF lacks: left out, not counted
  const std::string at_limit = write_temp("at_limit.yml", over);
  EXPECT_NO_THROW(robot.load_sphere_yaml(at_limit)) << "exactly 100,000 spheres";
  EXPECT_EQ(robot.sphere_count(), RobotModel::kMaxSpheres);
  over = spheres(10, kLinks);
  over.insert(over.find("  l1:\n"), "    - {center: [1, 1, 1], radius: 0.01}\n");  // an 11th sphere on l0
  const std::string too_many = write_temp("too_many.yml", over);
  const std::string e = error_of([&] { robot.load_sphere_yaml(too_many); });
  EXPECT_NE(e.find("more than 100000 spheres: a sphere model may have at most 100000"), std::string::npos) << e;
  // The 100,001st sphere is l9999's last, on the file's last line.
  const std::string last_line = std::to_string(std::count(over.begin(), over.end(), '\n'));
  EXPECT_EQ(e.rfind(too_many + ":" + last_line + ": ", 0), 0u) << "the line of the first sphere over: " << e;
  EXPECT_EQ(robot.sphere_count(), RobotModel::kMaxSpheres) << "on error the spheres are unchanged";
}

TEST(RobotModel, ReportOnceRemembersBoundedlyAndSaysWhatItStopsListing) {
  ReportOnce once;
  std::vector<std::string> report;
  for (int i = 0; i < 100000; ++i) report.push_back("unknown joint 'j" + std::to_string(i) + "' ignored");
  const std::vector<std::string> fresh = once.filter(report);  // a linear search of the seen ones for each, before
  ASSERT_EQ(fresh.size(), ReportOnce::kMaxRemembered + 1);
  EXPECT_EQ(fresh.front(), report.front());
  EXPECT_EQ(fresh[ReportOnce::kMaxRemembered - 1], report[ReportOnce::kMaxRemembered - 1]);
  EXPECT_EQ(fresh.back(), "more than " + std::to_string(ReportOnce::kMaxRemembered) +
                              " different warnings: further ones are not listed");
  EXPECT_EQ(once.remembered(), ReportOnce::kMaxRemembered) << "the state stays bounded";
  EXPECT_TRUE(once.filter(report).empty()) << "neither the listed ones nor the note again";
  EXPECT_TRUE(once.filter({"joint 'new' missing; using its default"}).empty());
  EXPECT_EQ(once.remembered(), ReportOnce::kMaxRemembered);
}

TEST(RobotModel, SphereYamlInRootFrameFeedsTheSphereKernels) {
  RobotModel robot = RobotModel::from_urdf_string(kChain);
  robot.load_sphere_yaml(write_temp("spheres.yml", R"(
collision_spheres:
  lower:
    - {center: [0.0, 0.0, 0.0], radius: 0.02}
    - {center: [0.03, 0.0, 0.0], radius: 0.015}
  tool:
    - center: [0, 0, 0.01]
      radius: 0.01
)"));
  EXPECT_EQ(robot.sphere_count(), 3u);
  const LinkPoses poses = robot.forward_kinematics({{"j1", 0.0}, {"j2", 0.0}});
  SphereCloud hand;
  robot.spheres_in_root(poses, {"lower"}, hand);
  ASSERT_EQ(hand.size(), 2u);
  EXPECT_DOUBLE_EQ(hand.cx[1], 0.23);
  EXPECT_DOUBLE_EQ(hand.cz[1], 0.1);
  SphereCloud all;
  robot.spheres_in_root(poses, {}, all);
  ASSERT_EQ(all.size(), 3u);
  // tool is rotated 90° about y, which maps its z onto world x: the centre is 0.01 beyond 0.25.
  EXPECT_NEAR(all.cx[2], 0.25 + 0.01, 1e-12);
  const std::vector<double> px{0.2, 0.2}, py{0.0, 0.0}, pz{0.1, 0.13};
  std::vector<double> d(2);
  kernels::signed_distance_to_spheres({hand.cx, hand.cy, hand.cz, hand.r}, {px, py, pz}, d);
  EXPECT_NEAR(d[0], -0.02, 1e-12);
  EXPECT_NEAR(d[1], 0.01, 1e-12);
  EXPECT_THROW(robot.spheres_in_root(poses, {"nope"}, all), ModelError);
}

TEST(RobotModel, BadFilesGiveClearErrorsNamingTheFile) {
  const auto message = [](auto&& f) { return error_of(f); };
  EXPECT_NE(message([] {
              (void)RobotModel::from_urdf_file("/nonexistent/robot.urdf");
            }).find("cannot read URDF file '/nonexistent/robot.urdf': it does not exist or is not a regular file"),
            std::string::npos);
  // Checked before anything opens the path: /dev/zero would be read until memory runs out.
  EXPECT_NE(message([] {
              (void)RobotModel::from_urdf_file("/dev/zero");
            }).find("cannot read URDF file '/dev/zero': it does not exist or is not a regular file"),
            std::string::npos);
  const std::string bad = write_temp("bad.urdf", "<robot name='x'><link name='a'/><joint name='j' type='revolute'>");
  EXPECT_NE(message([&] { (void)RobotModel::from_urdf_file(bad); }).find(bad + ": not a valid URDF"),
            std::string::npos);
  const std::string floating = write_temp("floating.urdf", R"(<robot name="f"><link name="a"/><link name="b"/>
    <joint name="free" type="floating"><parent link="a"/><child link="b"/></joint></robot>)");
  EXPECT_NE(message([&] { (void)RobotModel::from_urdf_file(floating); }).find("joint 'free' is floating"),
            std::string::npos);

  RobotModel robot = RobotModel::from_urdf_string(kChain);
  const std::string broken = write_temp("broken.yml", "collision_spheres:\n  lower: [ {center: [0, 0\n");
  EXPECT_NE(message([&] { robot.load_sphere_yaml(broken); }).find(broken + ":"), std::string::npos);
  EXPECT_NE(message([&] { robot.load_sphere_yaml(broken); }).find("malformed YAML"), std::string::npos);
  const std::string unknown =
      write_temp("unknown.yml", "collision_spheres:\n  elbow:\n    - {center: [0, 0, 0], radius: 0.1}\n");
  EXPECT_NE(message([&] {
              robot.load_sphere_yaml(unknown, {.strict_links = true});
            }).find(unknown + ":2: link 'elbow' is not in the URDF"),
            std::string::npos);
  const std::string infinite =
      write_temp("infinite.yml", "collision_spheres:\n  tool:\n    - {center: [0, 0, 0], radius: .inf}\n");
  EXPECT_NE(message([&] { robot.load_sphere_yaml(infinite); }).find("must be finite"), std::string::npos);
  const std::string typo =
      write_temp("typo.yml", "collision_sphere:\n  tool:\n    - {center: [0, 0, 0], radius: 0.1}\n");
  EXPECT_NE(message([&] {
              robot.load_sphere_yaml(typo);
            }).find(typo + ":1: unknown key 'collision_sphere' in the sphere model"),
            std::string::npos);
  const std::string raduis =
      write_temp("raduis.yml", "collision_spheres:\n  tool:\n    - {center: [0, 0, 0], raduis: 0.1}\n");
  EXPECT_NE(message([&] { robot.load_sphere_yaml(raduis); }).find(raduis + ":3: unknown key 'raduis' in a sphere"),
            std::string::npos);
  EXPECT_EQ(robot.sphere_count(), 0u) << "a failed load keeps the previous spheres";
  EXPECT_NE(message([&] {
              robot.load_sphere_yaml("/nonexistent/s.yml");
            }).find("cannot read sphere model file '/nonexistent/s.yml'"),
            std::string::npos);
  EXPECT_NE(message([&] {
              robot.load_sphere_yaml("/dev/zero");
            }).find("sphere model file '/dev/zero': it does not exist or is not a regular file"),
            std::string::npos);
}

// cuRobo's robot configs, in the shapes its real files have (ur5e.yml: spheres inline under
// robot_cfg: kinematics:; franka.yml: a path to a spheres file; negative radii; links of a gripper the
// URDF at hand does not have).
TEST(RobotModel, CuroboRobotConfigsLoadAsCuroboReadsThem) {
  RobotModel robot = RobotModel::from_urdf_string(kChain, "chain.urdf");
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "contactfuse_test_curobo";
  std::filesystem::create_directories(dir / "spheres");
  std::ofstream(dir / "spheres" / "chain.yml") << R"(# a cuRobo spheres file
robot: 'chain'
collision_spheres:
  upper:
    - "center": [0.0, 0.0, 0.0]
      "radius": 0.05
  lower:
    - "center": [0.0, 0.0, 0.0]
      "radius": 0.02
    - "center": [0.01, 0.0, 0.0]
      "radius": -10.0
  tool:
    - "center": [0.0, 0.0, 0.01]
      "radius": 0.01
  panda_leftfinger:
    - "center": [0.0, 0.01, 0.043]
      "radius": 0.011
  camera_mount:
    - "center": [0.0, 0.0, 0.0]
      "radius": 0.02
)";
  const std::string config = (dir / "chain_robot.yml").string();
  std::ofstream(config) << R"(robot_cfg:
  kinematics:
    urdf_path: "robot/chain.urdf"
    base_link: "base"
    ee_link: "tool"
    collision_link_names: ['lower', 'tool', 'panda_leftfinger']
    collision_spheres: "spheres/chain.yml"
    collision_sphere_buffer: 0.005
    self_collision_ignore: {"lower": ["tool"]}
    cspace:
      joint_names: ['j1', 'j2']
)";
  const SphereLoadReport report = robot.load_sphere_yaml(config);
  EXPECT_EQ(robot.sphere_count(), 2u);  // lower's enabled sphere and tool's; upper is not a collision link
  EXPECT_EQ(robot.spheres(robot.link_index("upper")).size(), 0u);
  EXPECT_EQ(report.disabled_spheres, 1u);
  // upper and camera_mount are not collision links: left out unchecked (camera_mount is not even in
  // the URDF, as in cuRobo's ur10e.yml), as cuRobo leaves them.
  EXPECT_EQ(report.links_left_out, 2u);
  ASSERT_EQ(report.warnings.size(), 2u);
  EXPECT_NE(report.warnings[0].find(
                config + ":6: collision_link_names names link 'panda_leftfinger', which is not in the URDF chain.urdf"),
            std::string::npos)
      << report.warnings[0];
  EXPECT_NE(report.warnings[1].find((dir / "spheres" / "chain.yml").string() +
                                    ":15: link 'panda_leftfinger' is not in the URDF"),
            std::string::npos)
      << report.warnings[1];
  try {
    (void)robot.load_sphere_yaml(config, {.strict_links = true});
    FAIL() << "strict loading took a link the URDF lacks";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("chain.yml:15: link 'panda_leftfinger'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(robot.sphere_count(), 2u) << "a failed load keeps the previous spheres";

  // ur5e.yml's shape: the spheres inline, every link kept (no collision_link_names), a link left with
  // its only sphere disabled.
  const std::string inline_config = write_temp("curobo_inline.yml", R"(robot_cfg:
  kinematics:
    collision_link_names: null
    collision_spheres:
      upper:
        - "center": [0.0, 0.0, 0.0]
          "radius": 0.05
      tool:
        - "center": [0.0, 0.0, 0.0]
          "radius": -1
)");
  const SphereLoadReport inline_report = robot.load_sphere_yaml(inline_config);
  EXPECT_EQ(robot.sphere_count(), 1u);
  EXPECT_EQ(inline_report.disabled_spheres, 1u);
  EXPECT_TRUE(inline_report.warnings.empty());
  EXPECT_THROW((void)robot.load_sphere_yaml(write_temp("curobo_bad.yml", "robot_cfg:\n  kinematics: 3\n")), ModelError);
  std::filesystem::remove_all(dir);
}

// URDF collision meshes are not read (the robot is its spheres): a link with collision geometry and
// no spheres is named, with its mesh URI as written.
TEST(RobotModel, ALinkWithCollisionGeometryButNoSpheresIsNamed) {
  RobotModel robot = RobotModel::from_urdf_string(R"(<robot name="r">
  <link name="base"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="arm"><collision><geometry><mesh filename="package://r_description/meshes/arm.stl"/></geometry></collision></link>
  <link name="marker"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="k" type="fixed"><parent link="arm"/><child link="marker"/></joint>
</robot>)",
                                                  "r.urdf");
  EXPECT_EQ(robot.links()[static_cast<std::size_t>(robot.link_index("arm"))].collision,
            "mesh 'package://r_description/meshes/arm.stl'");
  const SphereLoadReport report = robot.load_sphere_yaml(
      write_temp("r_spheres.yml", "collision_spheres:\n  base: [{center: [0, 0, 0], radius: 0.05}]\n"));
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("link 'arm' has collision geometry in the URDF (mesh "
                                    "'package://r_description/meshes/arm.stl') but no spheres"),
            std::string::npos)
      << report.warnings[0];
}

// A gripper's second finger follows the first through <mimic>: value = multiplier · leader + offset.
TEST(RobotModel, MimicJointsFollowTheirLeader) {
  const char* urdf = R"(<robot name="gripper">
  <link name="palm"/><link name="left"/><link name="right"/>
  <joint name="left_joint" type="prismatic"><parent link="palm"/><child link="left"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
  <joint name="right_joint" type="prismatic"><parent link="palm"/><child link="right"/>
    <axis xyz="0 1 0"/><limit lower="-0.05" upper="0.05" effort="1" velocity="1"/>
    <mimic joint="left_joint" multiplier="-1" offset="0.001"/></joint>
</robot>)";
  const RobotModel robot = RobotModel::from_urdf_string(urdf, "gripper.urdf");
  const RobotJoint& right = robot.joints()[static_cast<std::size_t>(robot.joint_index("right_joint"))];
  EXPECT_EQ(right.mimic_of, robot.joint_index("left_joint"));
  std::vector<std::string> notes;
  const LinkPoses poses = robot.forward_kinematics({{"left_joint", 0.03}}, &notes);
  EXPECT_NEAR(poses[static_cast<std::size_t>(robot.link_index("left"))].translation().y(), 0.03, 1e-15);
  EXPECT_NEAR(poses[static_cast<std::size_t>(robot.link_index("right"))].translation().y(), -0.029, 1e-15);
  EXPECT_TRUE(notes.empty()) << notes.front();  // a follower is not "missing"
  notes.clear();
  (void)robot.forward_kinematics({{"left_joint", 0.03}, {"right_joint", -0.029}}, &notes);
  EXPECT_TRUE(notes.empty()) << "a log that agrees with the mimic rule is not worth a word";
  (void)robot.forward_kinematics({{"left_joint", 0.03}, {"right_joint", 0.02}}, &notes);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("'right_joint' mimics 'left_joint'"), std::string::npos);

  // What moves with a joint: its subtree and its followers'. The tree alone says only "left".
  EXPECT_EQ(robot.links_in_subtree(robot.link_index("left")), std::vector<std::string>{"left"});
  EXPECT_EQ(robot.links_moved_by(robot.joint_index("left_joint")), (std::vector<std::string>{"left", "right"}));
  EXPECT_EQ(robot.links_moved_by(robot.joint_index("right_joint")), std::vector<std::string>{"right"})
      << "a follower leads nothing";
  EXPECT_TRUE(robot.links_moved_by(-1).empty());
  EXPECT_TRUE(robot.links_moved_by(99).empty());

  const auto error = [](const std::string& text) { return urdf_error(text, "m.urdf"); };
  std::string unknown = urdf;
  unknown.replace(unknown.find("joint=\"left_joint\""), 18, "joint=\"thumb\"");
  EXPECT_NE(error(unknown).find("m.urdf: joint 'right_joint' mimics joint 'thumb', which is not in the URDF"),
            std::string::npos)
      << error(unknown);
  std::string ring = urdf;
  const std::string left_limit = "<limit lower=\"0\" upper=\"0.04\" effort=\"1\" velocity=\"1\"/>";
  ring.replace(ring.find(left_limit), left_limit.size(), left_limit + "<mimic joint=\"right_joint\"/>");
  EXPECT_NE(error(ring).find("ring"), std::string::npos) << error(ring);
}

// A camera of 100,000 x 100,000 pixels would need 2 TB for one simulated image: refused with its
// line when sensors.yml is read, as are focal lengths and centres that are not finite.
TEST(SensorModel, CameraSizeIsBoundedAndItsIntrinsicsFinite) {
  const RobotModel robot = RobotModel::from_urdf_string(kChain);
  const auto error = [&](int width, int height, const std::string& cx = "2") {
    const std::string path = write_temp("cam.yml", "depth_camera:\n  link: tool\n  width: " + std::to_string(width) +
                                                       "\n  height: " + std::to_string(height) +
                                                       "\n  fx: 1\n  fy: 1\n  cx: " + cx + "\n  cy: 2\n");
    const std::string e = error_of([&] { (void)SensorModel::from_yaml_file(path, robot); });
    return e == "no error" ? e : e.substr(path.size());
  };
  EXPECT_EQ(error(100000, 100000),
            ":2: depth_camera: 100000 x 100000 pixels is too many; width and height must be at most 16384 and "
            "width x height at most 8388608");
  EXPECT_NE(error(16385, 1).find("16385 x 1 pixels is too many"), std::string::npos);
  EXPECT_NE(error(4096, 4096).find("4096 x 4096 pixels is too many"), std::string::npos)
      << "each side fits, the product does not";
  EXPECT_EQ(error(3840, 2160), "no error") << "a 4K sensor fits";
  EXPECT_EQ(error(16384, 512), "no error") << "2^23 pixels is the limit";
  EXPECT_NE(error(4, 4, ".nan").find("fx, fy, cx and cy must be finite"), std::string::npos);
  EXPECT_NE(error(4, 4, ".inf").find("must be finite"), std::string::npos);
}

// A misspelt key in sensors.yml is an error with its line: a camera whose "xyz" is misspelt used to
// stay at the link's origin without a word.
TEST(SensorModel, UnknownKeysAreErrorsWithTheirLine) {
  const RobotModel robot = RobotModel::from_urdf_string(kChain);
  const auto error = [&](const std::string& name, const std::string& text) {
    const std::string path = write_temp(name, text);
    const std::string e = error_of([&] { (void)SensorModel::from_yaml_file(path, robot); });
    return e == "no error" ? e : e.substr(path.size());
  };
  EXPECT_EQ(
      error("s1.yml", "forcetorque:\n  link: tool\n").rfind(":1: unknown key 'forcetorque' in the sensor file", 0), 0u);
  EXPECT_EQ(error("s2.yml",
                  "depth_camera:\n  link: tool\n  xzy: [0, 0, 0]\n  width: 4\n  height: 4\n  fx: 1\n  fy: 1\n  cx: 2\n "
                  " cy: 2\n")
                .rfind(":3: unknown key 'xzy' in depth_camera", 0),
            0u);
  EXPECT_EQ(error("s3.yml", "tactile_pads:\n  - {id: p, link: tool, rows: 2, cols: 2, pitch: 0.01, pich: 1}\n")
                .rfind(":2: unknown key 'pich' in a tactile pad", 0),
            0u);
  EXPECT_EQ(
      error("s4.yml", "force_torque:\n  link: tool\n  frame: x\n").rfind(":3: unknown key 'frame' in force_torque", 0),
      0u);
  EXPECT_EQ(error("s5.yml", "force_torque:\n  link: tool\n"), "no error");
  // The optional gravity correction: the hand's mass and centre of mass, checked.
  EXPECT_EQ(error("s8.yml", "force_torque:\n  link: tool\n  hand_mass_kg: 1.2\n  hand_com: [0, 0, 0.09]\n"),
            "no error");
  EXPECT_NE(error("s9.yml", "force_torque:\n  link: tool\n  hand_mass_kg: -1\n")
                .find(":3: force_torque: hand_mass_kg must lie in [0, 1000]"),
            std::string::npos);
  EXPECT_NE(
      error("s10.yml", "force_torque:\n  link: tool\n  hand_com: [0, 0, 1]\n").find("hand_com needs hand_mass_kg"),
      std::string::npos);
  {
    const SensorModel m = SensorModel::from_yaml_file(
        write_temp("s11.yml", "force_torque:\n  link: tool\n  hand_mass_kg: 0.5\n  hand_com: [0, 0.01, 0.02]\n"),
        robot);
    ASSERT_TRUE(m.hand_mass_kg.has_value());
    EXPECT_DOUBLE_EQ(*m.hand_mass_kg, 0.5);
    EXPECT_EQ(m.hand_com_m, Eigen::Vector3d(0, 0.01, 0.02));
    EXPECT_FALSE(SensorModel::from_yaml_file(write_temp("s12.yml", "force_torque:\n  link: tool\n"), robot)
                     .hand_mass_kg.has_value());
  }
  const RobotModel gripper =
      RobotModel::from_urdf_string(R"(<robot name="g"><link name="palm"/><link name="l"/><link name="r"/>
    <joint name="lj" type="prismatic"><parent link="palm"/><child link="l"/><axis xyz="0 1 0"/>
      <limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
    <joint name="rj" type="prismatic"><parent link="palm"/><child link="r"/><axis xyz="0 1 0"/>
      <limit lower="-0.04" upper="0" effort="1" velocity="1"/><mimic joint="lj" multiplier="-1"/></joint></robot>)");
  const std::string follower = write_temp("s7.yml", "compliant_joints: [rj]\n");
  try {
    (void)SensorModel::from_yaml_file(follower, gripper);
    ADD_FAILURE() << "a <mimic> follower was taken as a compliant joint";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("compliant joint 'rj' follows another joint"), std::string::npos) << e.what();
  }
  // yaml-cpp keeps both entries of a repeated key; a reader took one of them without a word.
  EXPECT_EQ(error("s6.yml", "force_torque:\n  link: tool\nforce_torque:\n  link: lower\n")
                .rfind(":3: key 'force_torque' appears twice in the sensor file (first at line 1)", 0),
            0u)
      << error("s6.yml", "force_torque:\n  link: tool\nforce_torque:\n  link: lower\n");
}

// When urdfdom refuses a file, its own reason comes with ours (it used to be printed bare on stderr).
TEST(RobotModel, TheUrdfParsersReasonIsPassedOn) {
  const auto error = [](const std::string& text) { return urdf_error(text, "r.urdf"); };
  const std::string two_roots = error(R"(<robot name="r"><link name="a"/><link name="b"/></robot>)");
  EXPECT_NE(two_roots.find("r.urdf: not a valid URDF robot description (urdfdom: "), std::string::npos) << two_roots;
  EXPECT_NE(two_roots.find("root"), std::string::npos) << two_roots;
  const std::string no_parent = error(R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="fixed"><parent link="nowhere"/><child link="b"/></joint></robot>)");
  EXPECT_NE(no_parent.find("(urdfdom: "), std::string::npos) << no_parent;
  EXPECT_NE(no_parent.find("nowhere"), std::string::npos) << no_parent;
  // The cases issue 13 lists as "only 'not a valid URDF robot description'": each now says why.
  const std::string nan_origin = error(R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="fixed"><parent link="a"/><child link="b"/><origin xyz="nan 0 0"/></joint></robot>)");
  EXPECT_NE(nan_origin.find("origin element for joint [j]"), std::string::npos) << nan_origin;
  const std::string nan_limit = error(R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="nan" upper="1" effort="1" velocity="1"/></joint></robot>)");
  EXPECT_NE(nan_limit.find("limit element for joint [j]"), std::string::npos) << nan_limit;
  const std::string twice = error(R"(<robot name="r"><link name="a"/><link name="a"/></robot>)");
  EXPECT_NE(twice.find("link 'a' is not unique"), std::string::npos) << twice;
}

}  // namespace
}  // namespace contactfuse

namespace contactfuse {
namespace {

TEST(RobotModel, SetSpheresReplacesALinksSpheresAndRefusesBadOnes) {
  RobotModel robot = RobotModel::from_urdf_file(CONTACTFUSE_DATA_DIR "/robot/robot.urdf");
  robot.load_sphere_yaml(CONTACTFUSE_DATA_DIR "/robot/spheres.yml");
  const int palm = robot.link_index("palm_link");
  ASSERT_GE(palm, 0);
  const std::size_t before = robot.sphere_count();
  robot.set_spheres(palm, {{Eigen::Vector3d(0, 0, 0.01), 0.02}});
  ASSERT_EQ(robot.spheres(palm).size(), 1u);
  EXPECT_DOUBLE_EQ(robot.spheres(palm)[0].radius_m, 0.02);
  EXPECT_LE(robot.sphere_count(), before);
  EXPECT_THROW(robot.set_spheres(-1, {}), ModelError);
  EXPECT_THROW(robot.set_spheres(static_cast<int>(robot.links().size()), {}), ModelError);
  EXPECT_THROW(robot.set_spheres(palm, {{Eigen::Vector3d(0, 0, 0), 0.0}}), ModelError);
  EXPECT_THROW(robot.set_spheres(palm, {{Eigen::Vector3d(std::nan(""), 0, 0), 0.01}}), ModelError);
  EXPECT_EQ(robot.spheres(palm).size(), 1u) << "a refused call changes nothing";
}

}  // namespace
}  // namespace contactfuse
