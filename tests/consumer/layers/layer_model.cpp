// contactfuse::model alone: a robot read from URDF text.
#include <contactfuse/model/robot_model.hpp>

#include <cstdio>

int main() {
  const auto robot = contactfuse::RobotModel::from_urdf_string(
      "<robot name='arm'><link name='base'/><link name='tip'/>"
      "<joint name='j' type='revolute'><parent link='base'/><child link='tip'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>");
  std::printf("model: %s with %zu links\n", robot.name().c_str(), robot.links().size());
  return robot.name() == "arm" && robot.links().size() == 2 && robot.link_index("tip") >= 0 ? 0 : 1;
}
