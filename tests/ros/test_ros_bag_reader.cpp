// rosbag_io::SensorReader on bags rosbag refuses after our structure check passed them: each refusal
// an InputError, and none of them keeps the bag's file open (a batch of many damaged bags in one
// process would otherwise run out of descriptors). Compiled when the build has ROS bag support.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/ros/bag_topics.hpp"
#include "ros/ros_bag_io.hpp"

namespace contactfuse {
namespace {

namespace fs = std::filesystem;

std::size_t open_descriptors() {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator("/proc/self/fd")) ++n;
  return n;
}

/// "#ROSBAG V2.0\n" and a bag header record of op and index_pos only: well formed for the structure
/// check (every record inside the file, the index where the file ends), refused by rosbag (a bag
/// header has conn_count and chunk_count too).
std::string header_only_bag(const fs::path& path) {
  std::string header;
  const auto field = [&header](const std::string& name, const std::string& value) {
    const std::uint32_t len = static_cast<std::uint32_t>(name.size() + 1 + value.size());
    header.append(reinterpret_cast<const char*>(&len), 4).append(name).append("=").append(value);
  };
  field("op", std::string(1, '\x03'));
  const std::uint64_t index_pos = 13 + 4 + (4 + 4) + (4 + 18) + 4;
  field("index_pos", std::string(reinterpret_cast<const char*>(&index_pos), 8));
  std::string bag = "#ROSBAG V2.0\n";
  const std::uint32_t header_len = static_cast<std::uint32_t>(header.size()), data_len = 0;
  bag.append(reinterpret_cast<const char*>(&header_len), 4)
      .append(header)
      .append(reinterpret_cast<const char*>(&data_len), 4);
  EXPECT_EQ(bag.size(), index_pos);
  std::ofstream(path, std::ios::binary) << bag;
  return path.string();
}

TEST(RosBagReader, ABagRosbagRefusesIsAnInputErrorAndKeepsNoDescriptor) {
  const BagTopicMap topics = load_bag_topic_map(CONTACTFUSE_DATA_DIR "/robot/topics.yml");
  const fs::path dir = fs::temp_directory_path() /
                       ("cf_ros_bag_reader_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::create_directories(dir);
  const std::string path = header_only_bag(dir / "header_only.bag");
  const std::size_t before = open_descriptors();
  for (int k = 0; k < 200; ++k) {
    try {
      rosbag_io::SensorReader reader(path, topics);
      ADD_FAILURE() << "a bag header without conn_count and chunk_count was read";
    } catch (const InputError& e) {
      if (k == 0) {
        EXPECT_NE(std::strstr(e.what(), "header_only.bag' cannot be read"), nullptr) << e.what();
      }
    }
  }
  EXPECT_EQ(open_descriptors(), before) << "200 refused bags left descriptors open";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace contactfuse
