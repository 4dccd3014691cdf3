// `contactfuse fuse -` as a streaming backend: the latency from writing the cloud that completes a
// frame to reading that frame's line, through pipes to the real CLI process (started once, fed one
// frame per iteration). One source, so every cloud completes a frame; Arg is the points per cloud.
//
//   BM_FuseLatency_LastCloudToLine/points
//
// The time is the round trip a frontend sees: its write, the CLI's read, parse, fusion, condensation,
// the frame's JSON and flush, and the frontend's read of the line.
//
//   BM_FuseCli_Log/threads      the whole `contactfuse fuse LOG -o /dev/null --threads N` process on a
//                               5 000-frame log (4 sources × 40 points a cloud around a moving contact:
//                               tactile, force-torque, a support source and a null source), written once
//                               to a temporary file; frames/s. Peak memory is measured with /usr/bin/time -v
//                               (docs/benchmarks.md): a spawned child's ru_maxrss counts this process's
//                               pages too (Linux keeps the high-water mark across exec)
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <benchmark/benchmark.h>

extern char** environ;

namespace contactfuse::bench {
namespace {

struct FuseProcess {
  pid_t pid = -1;
  int to = -1, from = -1;
  std::string pending;  // bytes read past the last line

  bool start() {
    int in[2], out[2];
    if (pipe(in) != 0 || pipe(out) != 0) return false;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in[0], 0);
    posix_spawn_file_actions_adddup2(&actions, out[1], 1);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addclose(&actions, in[1]);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    char arg0[] = "contactfuse", arg1[] = "fuse", arg2[] = "-", arg3[] = "--threads", arg4[] = "1";
    char* argv[] = {arg0, arg1, arg2, arg3, arg4, nullptr};
    const int rc = posix_spawn(&pid, CONTACTFUSE_CLI, &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    close(in[0]), close(out[1]);
    to = in[1], from = out[0];
    return rc == 0;
  }
  bool write_all(const std::string& s) const {
    for (std::size_t done = 0; done < s.size();) {
      const ssize_t n = ::write(to, s.data() + done, s.size() - done);
      if (n <= 0) return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }
  bool read_line() {
    char buffer[65536];
    for (;;) {
      const auto nl = pending.find('\n');
      if (nl != std::string::npos) {
        pending.erase(0, nl + 1);
        return true;
      }
      const ssize_t n = ::read(from, buffer, sizeof buffer);
      if (n <= 0) return false;
      pending.append(buffer, static_cast<std::size_t>(n));
    }
  }
  ~FuseProcess() {
    if (to >= 0) close(to);
    if (from >= 0) close(from);
    if (pid > 0) {
      int status = 0;
      waitpid(pid, &status, 0);
    }
  }
};

void BM_FuseLatency_LastCloudToLine(benchmark::State& state) {
  signal(SIGPIPE, SIG_IGN);
  FuseProcess fuse;
  if (!fuse.start() || !fuse.write_all("{\"sources\": [\"a\"]}\n")) {
    state.SkipWithError("cannot start " CONTACTFUSE_CLI);
    return;
  }
  // Clouds like a contact's: points within 2 cm of a spot that wanders, so that live voxels and a
  // contact persist from frame to frame (the timeout expires old entries after 1 s).
  std::mt19937_64 rng(3);
  std::normal_distribution<double> near(0.0, 0.01);
  const int points = static_cast<int>(state.range(0));
  std::vector<std::string> records;
  for (int k = 0; k < 256; ++k) {
    std::string r = "{\"t\": " + std::to_string(k) + ", \"source\": \"a\", \"likelihood\": 0.6, \"points\": [";
    for (int i = 0; i < points; ++i) {
      char p[96];
      std::snprintf(p, sizeof p, "%s[%.6f, %.6f, %.6f]", i ? ", " : "", 0.5 + near(rng), near(rng), 0.1 + near(rng));
      r += p;
    }
    records.push_back(r + "]}\n");
  }
  double t = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    std::string r = records[k % records.size()];
    // Each record's time, made to increase by 0.01 s a frame.
    const std::string stamp = "{\"t\": " + std::to_string(t) + ",";
    r.replace(0, r.find(',') + 1, stamp);
    t += 0.01, ++k;
    const auto start = std::chrono::steady_clock::now();
    if (!fuse.write_all(r) || !fuse.read_line()) {
      state.SkipWithError("the CLI stopped");
      break;
    }
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_FuseLatency_LastCloudToLine)->Arg(40)->Arg(400)->UseManualTime()->Unit(benchmark::kMicrosecond);

/// The 5 000-frame log of BM_FuseCli_Log (the same generator as tests use: deterministic, seed 1).
std::string stream_log() {
  const std::string path = (std::filesystem::temp_directory_path() / "contactfuse_bench_stream.jsonl").string();
  std::mt19937_64 rng(1);
  std::normal_distribution<double> unit(0.0, 1.0);
  struct Source {
    const char* name;
    const char* type;
    double spread_m, likelihood, offset_m;
  };
  const Source sources[] = {{"tactile", "regular", 0.004, 0.6, 0.0},
                            {"force_torque", "regular", 0.02, 0.05, 0.0},
                            {"simulator", "support", 0.006, 0.5, 0.0},
                            {"free_space", "null", 0.01, 1.0, 0.05}};
  std::ofstream out(path);
  out << R"({"sources": ["tactile", "force_torque", "simulator", "free_space"]})" << '\n';
  double t = 0.0;
  char number[64];
  for (int f = 0; f < 5000; ++f) {
    const double cx = 0.4 + 0.0005 * (f % 200);  // the contact slides 10 cm and starts over
    for (const Source& s : sources) {
      t += 0.001;
      std::snprintf(number, sizeof number, "%.6f", t);
      out << R"({"t": )" << number << R"(, "source": ")" << s.name << R"(", "type": ")" << s.type
          << R"(", "points": [)";
      for (int i = 0; i < 40; ++i) {
        std::snprintf(number, sizeof number, "%s[%.6f, %.6f, %.6f]", i ? ", " : "",
                      cx + s.offset_m + s.spread_m * unit(rng), 0.1 + s.spread_m * unit(rng),
                      0.3 + s.spread_m * unit(rng));
        out << number;
      }
      out << R"(], "likelihood": )" << s.likelihood << "}\n";
    }
  }
  return path;
}

void BM_FuseCli_Log(benchmark::State& state) {
  static const std::string log = stream_log();
  const std::string threads = std::to_string(state.range(0));
  for (auto _ : state) {
    pid_t pid = -1;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    std::string arg0 = "contactfuse", arg1 = "fuse", arg2 = log, arg3 = "-o", arg4 = "/dev/null", arg5 = "--threads",
                arg6 = threads;
    char* argv[] = {arg0.data(), arg1.data(), arg2.data(), arg3.data(), arg4.data(), arg5.data(), arg6.data(), nullptr};
    const int rc = posix_spawn(&pid, CONTACTFUSE_CLI, &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    int status = 0;
    if (rc != 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      state.SkipWithError("contactfuse fuse failed");
      break;
    }
  }
  state.SetItemsProcessed(state.iterations() * 5000);  // frames
}
BENCHMARK(BM_FuseCli_Log)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(8);

}  // namespace
}  // namespace contactfuse::bench
