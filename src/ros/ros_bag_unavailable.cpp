// ROS bags when contactfuse is built without ROS (CONTACTFUSE_WITH_ROS=OFF, or librosbag-dev not
// found): every use says so, naming the file.
#include "contactfuse/core/errors.hpp"
#include "ros/ros_bag_io.hpp"

namespace contactfuse {

bool ros_bags_supported() { return false; }

namespace rosbag_io {
namespace {
constexpr const char* kWhy =
    "this contactfuse was built without ROS bag support (librosbag-dev was not found, or "
    "CONTACTFUSE_WITH_ROS=OFF; scripts/setup.sh installs it)";
}  // namespace

struct SensorReader::Impl {};
SensorReader::SensorReader(const std::string& path, const BagTopicMap&) {
  throw InputError("ROS bag '" + path + "': " + kWhy);
}
SensorReader::~SensorReader() = default;
bool SensorReader::next(Message&) { return false; }
const std::string& SensorReader::damage() const {
  static const std::string none;
  return none;
}
const std::vector<std::string>& SensorReader::late_notes() const { return notes(); }
std::size_t SensorReader::rosbag_refusals() const { return 0; }
std::size_t SensorReader::late_uncounted() const { return 0; }
const std::vector<std::string>& SensorReader::notes() const {
  static const std::vector<std::string> none;
  return none;
}

struct FrameWriter::Impl {};
FrameWriter::FrameWriter(const std::string&, const std::string& name) {
  throw OutputError("ROS bag '" + name + "': " + kWhy);
}
FrameWriter::~FrameWriter() = default;
void FrameWriter::write(double, const std::string&, const std::vector<MarkerSphere>&, const std::vector<float>&) {}
void FrameWriter::close() {}

}  // namespace rosbag_io
}  // namespace contactfuse
