// A ROS bag through the shipped topic map: our structure and length checks, then rosbag on what they
// passed (src/ros/ros_bag_check.cpp says why rosbag cannot take a bag unchecked).
#include "contactfuse/ros/bag_topics.hpp"
#include "fuzz_common.hpp"
#include "ros/ros_bag_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace contactfuse;
  static const BagTopicMap topics = load_bag_topic_map(CONTACTFUSE_DATA_DIR "/robot/topics.yml");
  const std::string path = fuzz::as_file(data, size, ".bag");
  fuzz::expect_answer([&] {
    rosbag_io::SensorReader reader(path, topics);
    rosbag_io::Message m;
    while (reader.next(m)) {
    }
  });
  return 0;
}
