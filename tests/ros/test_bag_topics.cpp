// topics.yml, the map of a ROS bag's topics to the sensors: every form it takes, and each mistake
// refused with FILE:LINE and its reason. (Bags themselves are tested end to end with bags written by
// python3-rosbag: tests/cli/rosbag_check.py.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/ros/bag_topics.hpp"

namespace contactfuse {
namespace {

namespace fs = std::filesystem;

class BagTopicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cf_bag_topics_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& text, const std::string& name = "topics.yml") {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  /// The message of the ConfigError that loading `text` throws ("" when it loads).
  std::string error_of(const std::string& text) {
    try {
      (void)load_bag_topic_map(write(text));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(BagTopicsTest, ReadsEveryFormOfEveryKey) {
  const BagTopicMap m =
      load_bag_topic_map(write("joints: /joint_states\n"
                               "wrench: /ft/wrench\n"
                               "points: {topic: /obj/points, frame: root}\n"
                               "tactile:\n"
                               "  finger_1_tip: /tactile/f1\n"
                               "  finger_2_tip: {topic: /tactile/f2, rows: 8, cols: 3}\n"
                               "object_pose: {topic: /obj/pose, mesh: objects/box.obj}\n"
                               "hand: {commanded: /hand/cmd, actuated: /hand/act}\n"
                               "stamps: bag\n"
                               "reorder_s: 0.25\n"));
  EXPECT_EQ(m.joints, "/joint_states");
  EXPECT_EQ(m.wrench, "/ft/wrench");
  EXPECT_EQ(m.points.topic, "/obj/points");
  EXPECT_FALSE(m.points.camera_frame);
  ASSERT_EQ(m.tactile.size(), 2u);
  EXPECT_EQ(m.tactile[0].pad, "finger_1_tip");
  EXPECT_EQ(m.tactile[0].rows, 0);  // from each message's layout
  EXPECT_EQ(m.tactile[1].topic, "/tactile/f2");
  EXPECT_EQ(m.tactile[1].rows, 8);
  EXPECT_EQ(m.tactile[1].cols, 3);
  EXPECT_EQ(m.object_pose.topic, "/obj/pose");
  EXPECT_EQ(m.object_pose.mesh,
            fs::absolute(dir_ / "objects/box.obj").lexically_normal().string());  // from the file's folder
  EXPECT_EQ(m.hand.commanded, "/hand/cmd");
  EXPECT_EQ(m.hand.actuated, "/hand/act");
  EXPECT_FALSE(m.header_stamps);
  EXPECT_DOUBLE_EQ(m.reorder_s, 0.25);
}

TEST_F(BagTopicsTest, DefaultsAreHeaderStampsCameraFrameAndHalfASecond) {
  const BagTopicMap m = load_bag_topic_map(write("points: /cloud\n"));
  EXPECT_TRUE(m.points.camera_frame);
  EXPECT_TRUE(m.header_stamps);
  EXPECT_DOUBLE_EQ(m.reorder_s, 0.5);
  EXPECT_TRUE(m.joints.empty());
}

TEST_F(BagTopicsTest, MistakesNameTheLineAndTheReason) {
  {
    const std::string e = error_of("joints: /j\nforcetorque: /w\n");
    EXPECT_NE(e.find("topics.yml:2: unknown key 'forcetorque'"), std::string::npos) << e;
    EXPECT_NE(e.find("known: joints, wrench"), std::string::npos) << e;
  }
  EXPECT_NE(error_of("joints: /j\nwrench: /j\n").find(":2: topic /j is mapped twice (first at line 1)"),
            std::string::npos);
  EXPECT_NE(error_of("joints: joint_states\n").find(":1: joints must be a topic name starting with '/'"),
            std::string::npos);
  EXPECT_NE(error_of("points: {topic: /p, frame: optical}\n").find("points.frame must be camera or root"),
            std::string::npos);
  EXPECT_NE(error_of("points: {frame: root}\n").find("points needs 'topic'"), std::string::npos);
  EXPECT_NE(error_of("tactile: {f1: {topic: /t, rows: 8}}\n").find("needs both rows and cols"), std::string::npos);
  EXPECT_NE(error_of("tactile: {f1: {topic: /t, rows: 0, cols: 3}}\n").find("rows and cols must be in [1, 4096]"),
            std::string::npos);
  EXPECT_NE(error_of("tactile: {f1: {topic: /t, size: 3}}\n").find("unknown key 'size' in tactile.f1"),
            std::string::npos);
  EXPECT_NE(error_of("joints: /j\nstamps: receipt\n").find(":2: stamps must be header or bag"), std::string::npos);
  EXPECT_NE(error_of("joints: /j\nreorder_s: -1\n").find("reorder_s must be in [0, 60] s"), std::string::npos);
  EXPECT_NE(error_of("joints: /j\nreorder_s: .nan\n").find("reorder_s must be in [0, 60] s"), std::string::npos);
  EXPECT_NE(error_of("joints: /j\njoints: /k\n").find(":2: key 'joints' appears twice"), std::string::npos);
  EXPECT_NE(error_of("").find("the topic map is empty"), std::string::npos);
  EXPECT_NE(error_of("hand: {}\n").find("maps no topic"), std::string::npos);
  EXPECT_NE(error_of("joints: [/a, /b]\n").find("joints must be a topic name"), std::string::npos);
  EXPECT_NE(error_of("joints: {oops\n").find("malformed YAML"), std::string::npos);
  try {
    (void)load_bag_topic_map((dir_ / "missing.yml").string());
    FAIL() << "a missing file loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.yml"), std::string::npos) << e.what();
  }
}

TEST_F(BagTopicsTest, IsRosBagLooksAtTheFirstBytesOnly) {
  EXPECT_TRUE(is_ros_bag(write("#ROSBAG V2.0\nrest", "a.bag")));
  EXPECT_TRUE(is_ros_bag(write("#ROSBAG V1.2\n", "old.jsonl")));  // by content, not by name
  EXPECT_FALSE(is_ros_bag(write("{\"t\": 0}\n", "b.bag")));
  EXPECT_FALSE(is_ros_bag(write("#ROSBA", "short.bag")));
  EXPECT_FALSE(is_ros_bag((dir_ / "none.bag").string()));
  EXPECT_FALSE(is_ros_bag(dir_.string()));  // a folder
}

}  // namespace
}  // namespace contactfuse
