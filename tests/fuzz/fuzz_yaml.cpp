// The YAML files: sphere model, sensor description, run config and ROS topic map, each read from the
// same bytes (they share one reading layer, util/yaml_reader.hpp).
#include "contactfuse/ros/bag_topics.hpp"
#include "contactfuse/io/run_config.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace contactfuse;
  static const RobotDescription shipped = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const std::string path = fuzz::as_file(data, size, ".yml");
  fuzz::expect_answer([&] {
    RobotModel robot = shipped.robot;
    (void)robot.load_sphere_yaml(path);
  });
  fuzz::expect_answer([&] { (void)SensorModel::from_yaml_file(path, shipped.robot); });
  fuzz::expect_answer([&] { load_run_config(path).validate(); });
  fuzz::expect_answer([&] { (void)load_bag_topic_map(path); });
  return 0;
}
