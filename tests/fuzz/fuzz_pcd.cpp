// A PCD file named by a points record: the header check, then PCL's reader on what the check passed.
#include <filesystem>

#include "contactfuse/model/sensor_model.hpp"
#include "fuzz_common.hpp"
#include "io/sensor_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace contactfuse;
  static const RobotDescription robot = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const std::string path = fuzz::as_file(data, size, ".pcd");
  const std::string record = "{\"t\": 0, \"type\": \"points\", \"pcd\": \"" + path + "\"}";
  SensorRecord out;
  fuzz::expect_answer([&] { parse_sensor_record(record, robot.sensors, "", out); });
  return 0;
}
