// Generators, frames/s and hypotheses/s on the shipped robot.
//
//   ForceTorque   one wrench → sample the line of action across the hand's box → keep the samples on
//                 the hand's spheres
//   Tactile       four pads (3 × 24 + 64 taxels), all pressed
//   Motion        predicted hand surface (palm and three fingers) at 5 mm spacing, its leading side
//                 (the default) as the bent arm turns 0.02 rad a frame about its base
//   FingerPose    a compliant distal joint deflected: its finger's surface at 3 mm spacing
//   NullBoxes     a 60 × 60 × 5 cm box under the table at 5 mm spacing
//   Simulator     hand surface samples against a box mesh at its perceived pose
// The range generator is measured on a whole sensor log in bench_run.cpp (it needs an object's views).
#include <benchmark/benchmark.h>

#include "contactfuse/generators/force_torque_generator.hpp"
#include "contactfuse/generators/simulator_generator.hpp"
#include "contactfuse/generators/surface_generators.hpp"
#include "contactfuse/generators/tactile_generator.hpp"

namespace contactfuse::bench {
namespace {

/// The shipped robot (data/robot).
RobotDescription shipped() { return load_robot_description(CONTACTFUSE_DATA_DIR "/robot"); }

const std::vector<std::string> kHand{"palm_link",       "finger_1_proximal", "finger_1_distal", "finger_2_proximal",
                                     "finger_2_distal", "finger_3_proximal", "finger_3_distal"};

void report(benchmark::State& state, std::size_t hypotheses) {
  // A generator that made nothing timed its early return: the input no longer exercises it.
  if (hypotheses == 0) state.SkipWithError("the generator made no hypotheses: the benchmark's input is stale");
  state.SetItemsProcessed(state.iterations());  // frames
  state.counters["hypotheses/frame"] = static_cast<double>(hypotheses) / static_cast<double>(state.iterations());
  state.counters["hypotheses/s"] = benchmark::Counter(static_cast<double>(hypotheses), benchmark::Counter::kIsRate);
}

void BM_Generator_ForceTorque(benchmark::State& state) {
  const RobotDescription shipped = contactfuse::bench::shipped();
  const RobotModel& robot = shipped.robot;
  const SensorModel& sensors = shipped.sensors;
  const ForceTorqueGenerator ft(robot, sensors);
  const LinkPoses poses = robot.forward_kinematics({{"arm_joint_2", 0.6}, {"finger_1_proximal_joint", 0.7}});
  const Eigen::Vector3d force(1.0, -3.0, 4.0), torque(0.05, 0.02, -0.01);
  std::size_t hypotheses = 0;
  for (auto _ : state) {
    const HypothesisCloud cloud = ft.generate(force, torque, poses, 0.0);
    hypotheses += cloud.size();
    benchmark::DoNotOptimize(cloud.x_m.data());
  }
  report(state, hypotheses);
}
BENCHMARK(BM_Generator_ForceTorque)->Unit(benchmark::kMicrosecond);

void BM_Generator_Tactile(benchmark::State& state) {
  const RobotDescription s = shipped();
  TactileGenerator tactile(s.robot, s.sensors);
  const LinkPoses poses = s.robot.forward_kinematics({});
  std::vector<TactileReading> frame;
  for (const TactilePad& pad : s.sensors.pads)
    frame.push_back({pad.id, std::vector<double>(static_cast<std::size_t>(pad.rows * pad.cols), 1.0)});
  std::size_t hypotheses = 0;
  for (auto _ : state) hypotheses += tactile.generate(frame, poses, 0.0).size();
  report(state, hypotheses);
}
BENCHMARK(BM_Generator_Tactile)->Unit(benchmark::kMicrosecond);

void BM_Generator_MotionEstimation(benchmark::State& state) {
  const RobotDescription s = shipped();
  MotionEstimationConfig config;
  config.links = kHand;
  MotionEstimationGenerator motion(s.robot, config);
  std::size_t hypotheses = 0;
  // The arm bent at the shoulder (arm_joint_2 0.5 rad) and turning about its base 0.02 rad a frame:
  // the hand moves about 1.5 cm a frame, past min_advance_m (a still or creeping hand predicts
  // nothing); a sawtooth of 50 frames keeps the joint in range.
  (void)motion.generate({{"arm_joint_1", -0.02}, {"arm_joint_2", 0.5}}, 0.0);  // the state it predicts from
  std::size_t frame = 0;
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): Google Benchmark's loop idiom
    const double q = 0.02 * static_cast<double>(frame++ % 50);
    hypotheses += motion.generate({{"arm_joint_1", q}, {"arm_joint_2", 0.5}}, 0.1 * static_cast<double>(frame)).size();
  }
  report(state, hypotheses);
}
BENCHMARK(BM_Generator_MotionEstimation)->Unit(benchmark::kMicrosecond);

void BM_Generator_FingerPose(benchmark::State& state) {
  const RobotDescription s = shipped();
  FingerPoseGenerator finger(s.robot, s.sensors.compliant_joints);
  (void)finger.generate({{"finger_1_distal_joint", 0.2}}, false, 0.0);  // sets the reference
  std::size_t hypotheses = 0;
  double t = 0.0;
  for (auto _ : state)
    hypotheses += finger.generate({{"finger_1_distal_joint", 0.3}}, false, t += 0.01).size();  // deflected
  report(state, hypotheses);
}
BENCHMARK(BM_Generator_FingerPose)->Unit(benchmark::kMicrosecond);

void BM_Generator_NullBoxes(benchmark::State& state) {
  const std::vector<NullBox> table{
      {Eigen::Vector3d(0.3, -0.3, -0.05), Eigen::Vector3d(0.9, 0.3, 0.0)}};  // under a table top
  std::size_t hypotheses = 0;
  for (auto _ : state) hypotheses += null_box_cloud(table, 0.0).size();
  report(state, hypotheses);
}
BENCHMARK(BM_Generator_NullBoxes)->Unit(benchmark::kMicrosecond);

void BM_Generator_Simulator(benchmark::State& state) {
  const RobotDescription s = shipped();
  SimulatorGeneratorConfig config;
  config.links = kHand;
  SimulatorGenerator sim(s.robot, TriangleMesh::box({0.08, 0.08, 0.08}), config);
  const LinkPoses poses = s.robot.forward_kinematics({});
  Eigen::Isometry3d box = Eigen::Isometry3d::Identity();
  box.translation() =
      poses[static_cast<std::size_t>(s.robot.link_index("palm_link"))].translation() + Eigen::Vector3d(0, 0, 0.1);
  std::size_t hypotheses = 0;
  for (auto _ : state) hypotheses += sim.generate(poses, box, 0.0).size();
  report(state, hypotheses);
}
BENCHMARK(BM_Generator_Simulator)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace contactfuse::bench
