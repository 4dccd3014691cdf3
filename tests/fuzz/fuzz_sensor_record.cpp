// A sensor-log record (docs/sensor_log.md), checked against the shipped robot's sensors; relative
// "pcd" and "mesh" paths resolve in an empty folder.
#include <filesystem>

#include "contactfuse/model/sensor_model.hpp"
#include "fuzz_common.hpp"
#include "io/sensor_log.hpp"

namespace {
const contactfuse::RobotDescription& robot() {
  static const contactfuse::RobotDescription r = contactfuse::load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  return r;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace contactfuse;
  static const std::string empty = (std::filesystem::temp_directory_path() / "contactfuse_fuzz_empty").string();
  static const bool made = std::filesystem::create_directories(empty) || true;
  (void)made;
  SensorRecord record;
  fuzz::expect_answer([&] { parse_sensor_record(fuzz::text(data, size), robot().sensors, empty, record); });
  return 0;
}
