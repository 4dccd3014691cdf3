// The sensor-level Pipeline (streams/pipeline.hpp) one step at a time, as a robot's control loop
// calls it: a joint state and a wrench every step, with or without every tactile pad, the shipped
// robot and the default run config. Items are steps; each iteration is one step of a long run, so
// the figures are the steady state (the generators' and the integrator's history included).
//
//   BM_PipelineStep_JointsAndWrench/threads   a 3 N push on the hand, joints moving 1 mrad a step
//   BM_PipelineStep_WithTactile/threads       the same plus every pad, one taxel patch pressed
#include <benchmark/benchmark.h>

#include <cmath>

#include "contactfuse/streams/pipeline.hpp"

namespace contactfuse::bench {
namespace {

const std::string kRobot = CONTACTFUSE_DATA_DIR "/robot";

Pipeline make_pipeline(int threads) {
  RunConfig config;
  config.generators.threads = config.integrator.threads = threads;
  return Pipeline::from_folder(kRobot, config);
}

SensorReadings readings_at(const Pipeline& pipeline, std::size_t step, bool tactile) {
  SensorReadings r;
  r.t_s = 0.01 * static_cast<double>(step);
  const double wobble = 0.001 * std::sin(0.1 * static_cast<double>(step));
  r.joints = {{"arm_joint_2", 0.6 + wobble}, {"arm_joint_4", -0.9}, {"finger_1_proximal_joint", 0.7}};
  r.wrench = Wrench{Eigen::Vector3d(0.3, -0.2, -3.0), Eigen::Vector3d(0.06, 0.09, 0.0)};
  if (tactile)
    for (const TactilePad& pad : pipeline.robot().sensors.pads) {
      const auto rows = static_cast<std::size_t>(pad.rows), cols = static_cast<std::size_t>(pad.cols);
      TactileReading reading{pad.id, std::vector<double>(rows * cols, 0.0)};
      reading.values[cols + 1] = 0.8;  // a 2 × 2 patch near a corner
      reading.values[cols + 2] = 0.6;
      reading.values[2 * cols + 1] = 0.6;
      reading.values[2 * cols + 2] = 0.4;
      r.tactile.push_back(std::move(reading));
    }
  return r;
}

void run_steps(benchmark::State& state, bool tactile) {
  Pipeline pipeline = make_pipeline(static_cast<int>(state.range(0)));
  std::size_t step = 0, frames = 0;
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): Google Benchmark's loop variable
    state.PauseTiming();
    SensorReadings r = readings_at(pipeline, step++, tactile);
    state.ResumeTiming();
    const PipelineStep out = pipeline.step(std::move(r));
    frames += out.frames.size();
    if (!out.failures.empty()) state.SkipWithError(out.failures.front().message.c_str());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["frames_per_step"] = benchmark::Counter(static_cast<double>(frames) / static_cast<double>(step));
}

void BM_PipelineStep_JointsAndWrench(benchmark::State& state) { run_steps(state, false); }
void BM_PipelineStep_WithTactile(benchmark::State& state) { run_steps(state, true); }

BENCHMARK(BM_PipelineStep_JointsAndWrench)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_PipelineStep_WithTactile)->Arg(1)->Arg(2)->UseRealTime();

}  // namespace
}  // namespace contactfuse::bench
