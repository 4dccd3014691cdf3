// Generators (issue 4), frames/s and hypotheses/s on the shipped robot.
//
//   ForceTorque   one wrench → sample the line of action across the hand's box → keep the samples on
//                 the hand's spheres
#include <benchmark/benchmark.h>

#include "contactfuse/force_torque_generator.hpp"

namespace contactfuse::bench {
namespace {

void BM_Generator_ForceTorque(benchmark::State& state) {
  const std::string dir = CONTACTFUSE_DATA_DIR "/robot";
  RobotModel robot = RobotModel::from_urdf_file(dir + "/robot.urdf");
  robot.load_sphere_yaml(dir + "/spheres.yml");
  const SensorModel sensors = SensorModel::from_yaml_file(dir + "/sensors.yml", robot);
  const ForceTorqueGenerator ft(robot, sensors);
  const LinkPoses poses = robot.forward_kinematics({{"arm_joint_2", 0.6}, {"finger_1_proximal_joint", 0.7}});
  const Eigen::Vector3d force(1.0, -3.0, 4.0), torque(0.05, 0.02, -0.01);
  std::size_t hypotheses = 0;
  for (auto _ : state) {
    const HypothesisCloud cloud = ft.generate(force, torque, poses, 0.0);
    hypotheses += cloud.size();
    benchmark::DoNotOptimize(cloud.x_m.data());
  }
  state.SetItemsProcessed(state.iterations());  // frames
  state.counters["hypotheses/frame"] = static_cast<double>(hypotheses) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Generator_ForceTorque)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace contactfuse::bench
