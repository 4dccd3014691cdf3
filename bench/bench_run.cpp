// `contactfuse run` end to end: sensor log text in, frames out, on the shipped sample logs:
// parsing, the frame's generators in parallel, fusion and condensation. Items are sensor frames.
//
//   BM_Run/LOG/threads          every generator the log feeds
//   BM_Generator_Range/threads  camera_push with only the range generator (ICP + OGM update; the
//                               first frame builds the OGM), parsing included
//   BM_Range_FirstView_Dense    one frame: a 226 800-point first view (PCD parsing, the largest
//                               cluster, the OGM's ray casting and its voxels)
// The models and the generator set are built outside the timed region; each iteration replays the
// whole log into a fresh GeneratorSet and Integrator (both keep history).
#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <benchmark/benchmark.h>

#include "contactfuse/streams/generate_stream.hpp"

namespace contactfuse::bench {
namespace {

void replay(benchmark::State& state, const std::string& log, GeneratorSetConfig config,
            const std::string& logs_dir = CONTACTFUSE_DATA_DIR "/logs") {
  static const RobotDescription models = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const int threads = static_cast<int>(state.range(0));
  std::ifstream file(logs_dir + "/" + log + ".jsonl");
  std::ostringstream text;
  text << file.rdbuf();
  config.threads = threads;
  IntegratorConfig integrator_config;
  integrator_config.threads = threads;
  GenerateStreamOptions options;
  options.base_dir = logs_dir;
  std::size_t frames = 0, clouds = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto generators = std::make_unique<GeneratorSet>(models.robot, models.sensors, config);
    auto integrator = std::make_unique<Integrator>(integrator_config);
    std::istringstream in(text.str());
    std::ostringstream out, err;
    state.ResumeTiming();
    const GenerateStats stats =
        generate_stream(in, log, out, err, models.sensors, *generators, integrator.get(), options);
    if (stats.rejected + stats.failures > 0) state.SkipWithError(err.str().c_str());
    frames += stats.sensor_frames, clouds += stats.clouds;
    state.PauseTiming();
    generators.reset(), integrator.reset();  // teardown is not the pipeline's cost either
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(frames));
  state.counters["clouds/frame"] = static_cast<double>(clouds) / static_cast<double>(std::max<std::size_t>(frames, 1));
}

void BM_Run(benchmark::State& state, const char* log) { replay(state, log, {}); }
BENCHMARK_CAPTURE(BM_Run, tactile_touch, "tactile_touch")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Run, force_touch, "force_touch")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Run, camera_push, "camera_push")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Generator_Range(benchmark::State& state) {
  GeneratorSetConfig only_range;
  only_range.tactile.enabled = only_range.force_torque.enabled = only_range.finger_pose.enabled = false;
  only_range.motion.enabled = only_range.simulator.enabled = only_range.null.enabled = false;
  replay(state, "camera_push", only_range);
}
BENCHMARK(BM_Generator_Range)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

/// A dense first view, as a real depth camera segments an object: the shipped camera_push first view
/// (2 800 points, 6.5 mm apart) with each point spread into a 9 × 9 patch over its pixel, 226 800
/// points, written once to a temporary folder with a one-frame log (camera_push's first frame).
std::string dense_view_logs() {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / "contactfuse_bench_dense_view";
  fs::create_directories(root / "logs"), fs::create_directories(root / "objects");
  fs::copy_file(CONTACTFUSE_DATA_DIR "/objects/box.obj", root / "objects/box.obj",
                fs::copy_options::overwrite_existing);
  std::ifstream pcd(CONTACTFUSE_DATA_DIR "/logs/camera_push_first_view.pcd");
  std::string line;
  while (std::getline(pcd, line) && line != "DATA ascii") {
  }
  std::vector<std::array<double, 3>> dense;
  constexpr int k = 9;
  constexpr double pixel_m = 0.0065;
  double x, y, z;
  while (pcd >> x >> y >> z)
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j)
        dense.push_back({x + ((i + 0.5) / k - 0.5) * pixel_m, y + ((j + 0.5) / k - 0.5) * pixel_m, z});
  std::ofstream out(root / "logs/dense_view.pcd");
  out << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << dense.size()
      << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << dense.size() << "\nDATA ascii\n";
  out.precision(6);
  for (const auto& p : dense) out << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  std::ifstream log(CONTACTFUSE_DATA_DIR "/logs/camera_push.jsonl");
  std::ofstream first(root / "logs/dense_first_view.jsonl");
  for (int n = 0; n < 5 && std::getline(log, line); ++n) {  // t = 0: hand, joints, wrench, points, object pose
    const auto at = line.find("camera_push_first_view.pcd");
    if (at != std::string::npos) line.replace(at, std::string("camera_push_first_view.pcd").size(), "dense_view.pcd");
    first << line << '\n';
  }
  return (root / "logs").string();
}

void BM_Range_FirstView_Dense(benchmark::State& state) {
  static const std::string logs = dense_view_logs();
  GeneratorSetConfig only_range;
  only_range.tactile.enabled = only_range.force_torque.enabled = only_range.finger_pose.enabled = false;
  only_range.motion.enabled = only_range.simulator.enabled = only_range.null.enabled = false;
  replay(state, "dense_first_view", only_range, logs);
}
BENCHMARK(BM_Range_FirstView_Dense)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace
}  // namespace contactfuse::bench
