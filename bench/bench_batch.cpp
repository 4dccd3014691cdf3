// `contactfuse run --out-dir` over the touch experiment's 45 logs (3 shipped objects × 15 touches,
// seed 1, written once before timing): every generator the logs feed (tactile, force-torque, range,
// finger pose, motion, simulator with its pose refinement), fusion, condensation and the frames
// files. Items are sensor frames (11 per log); Arg is the number of logs run at once.
//
//   BM_Batch_ExperimentLogs/threads
#include <filesystem>
#include <fstream>

#include <benchmark/benchmark.h>

#include "contactfuse/sim/experiment_runner.hpp"
#include "contactfuse/streams/batch_run.hpp"

namespace contactfuse::bench {
namespace {
namespace fs = std::filesystem;

const RobotDescription& models() {
  static const RobotDescription m = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  return m;
}

/// The experiment's logs, simulated once per process into a temporary folder.
const std::vector<std::string>& experiment_logs() {
  static const std::vector<std::string> logs = [] {
    const fs::path dir = fs::temp_directory_path() / "contactfuse_bench_batch_logs";
    fs::remove_all(dir);
    fs::create_directories(dir);
    ExperimentConfig config;
    config.configurations = {{"Tactile", {"tactile"}}};  // the logs are what we want; one cheap row
    std::vector<ExperimentObject> objects;
    for (const char* name : {"box", "cylinder", "sprayer"})
      objects.push_back({name, std::string(CONTACTFUSE_DATA_DIR "/objects/") + name + ".obj"});
    const ExperimentResult r = run_experiment(models(), objects, config, {});
    std::vector<std::string> paths;
    for (const ExperimentTouchLog& log : r.logs) {
      const fs::path p = dir / (log.object + "_" + std::to_string(log.touch) + ".jsonl");
      std::ofstream(p, std::ios::binary) << log.log;
      paths.push_back(p.string());
    }
    return list_logs({dir.string()});
  }();
  return logs;
}

void BM_Batch_ExperimentLogs(benchmark::State& state) {
  const std::vector<std::string>& logs = experiment_logs();
  BatchRunOptions options;
  options.out_dir = (fs::temp_directory_path() / "contactfuse_bench_batch_frames").string();
  options.threads = static_cast<int>(state.range(0));
  std::size_t frames = 0;
  for (auto _ : state) {
    const BatchSummary s = run_logs(logs, models(), RunConfig{}, options);
    if (s.errors + s.failures + s.rejected > 0) state.SkipWithError("a log failed");
    frames += s.sensor_frames;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(frames));
  state.counters["logs"] = static_cast<double>(logs.size());
}
BENCHMARK(BM_Batch_ExperimentLogs)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
}  // namespace contactfuse::bench
