// `contactfuse run --out-dir` over the touch experiment's 45 logs (3 shipped objects × 15 touches,
// seed 1, written once before timing): every generator the logs feed (tactile, force-torque, range,
// finger pose, motion, simulator with its pose refinement), fusion, condensation and the frames
// files. Items are sensor frames (11 per log); Arg is the number of logs run at once.
//
//   BM_Batch_ExperimentLogs/threads
//
// And one long log, as a robot that touches the same object again and again records it: the box's 15
// touch logs one after the other, times shifted so that they follow on (1.1 s a touch), the whole
// repeated kLongLogRounds times (990 sensor frames, 99 s of robot time at 10 Hz); one log, the
// generators and the integrator on Arg threads (issue "Whole-pipeline throughput": an hour at 30 Hz
// in two minutes is 900 sensor frames/s).
//
//   BM_Batch_LongLog/threads
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>

#include "contactfuse/sim/experiment_runner.hpp"
#include "contactfuse/streams/batch_run.hpp"
#include "contactfuse/streams/generate_stream.hpp"
#include "contactfuse/streams/log_input.hpp"
#include "util/text_format.hpp"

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

constexpr int kLongLogRounds = 6;

/// A sensor log's line with its time `"t": T` shifted by `offset_s` (every record starts so).
std::string shifted(const std::string& line, double offset_s) {
  const std::string key = "{\"t\": ";
  if (line.rfind(key, 0) != 0) return line;
  const std::size_t end = line.find(',', key.size());
  const double t = std::stod(line.substr(key.size(), end - key.size())) + offset_s;
  return key + format_number(t) + line.substr(end);
}

/// The long log (see the top), written once per process.
const std::string& long_log() {
  static const std::string path = [] {
    const fs::path p = fs::temp_directory_path() / "contactfuse_bench_long_log.jsonl";
    std::ofstream out(p, std::ios::binary);
    double offset_s = 0.0;
    for (int round = 0; round < kLongLogRounds; ++round)
      for (const std::string& log : experiment_logs()) {
        if (fs::path(log).filename().string().rfind("box_", 0) != 0) continue;
        std::ifstream in(log, std::ios::binary);
        for (std::string line; std::getline(in, line);) out << shifted(line, offset_s) << '\n';
        offset_s += 1.1;  // a touch's 11 frames at 10 Hz
      }
    return p.string();
  }();
  return path;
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

void BM_Batch_LongLog(benchmark::State& state) {
  // The run job as `contactfuse run` does it (run_logs would run each log on one thread: the logs are
  // its parallel unit), the frames to a string.
  RunConfig config;
  config.generators.threads = config.integrator.threads = static_cast<int>(state.range(0));
  GenerateStreamOptions options;
  options.base_dir = fs::path(long_log()).parent_path().string();
  options.detach_after_s = config.integrator.timeout_s;
  std::size_t frames = 0;
  for (auto _ : state) {
    GeneratorSet generators(models().robot, models().sensors, config.generators);
    Integrator integrator(config.integrator);
    LogInput log = LogInput::open(long_log());
    std::ostringstream out, err;
    const GenerateStats s = generate_log(log, out, err, models().sensors, generators, &integrator, options);
    if (s.failures + s.rejected > 0 || s.write_failed) state.SkipWithError("the long log failed");
    frames += s.sensor_frames;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(frames));
  state.counters["sensor_frames"] = static_cast<double>(frames) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Batch_LongLog)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace contactfuse::bench
