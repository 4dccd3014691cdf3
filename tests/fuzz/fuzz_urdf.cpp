// A URDF robot description: urdfdom's parser, then our model's checks (tree, joints, mimics) and FK.
#include "contactfuse/model/robot_model.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace contactfuse;
  fuzz::expect_answer([&] {
    const RobotModel robot = RobotModel::from_urdf_string(std::string(fuzz::text(data, size)), "fuzz.urdf");
    (void)robot.forward_kinematics({});
    for (std::size_t j = 0; j < robot.joints().size(); ++j) (void)robot.links_moved_by(static_cast<int>(j));
  });
  return 0;
}
