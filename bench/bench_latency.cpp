// `contactfuse fuse -` as a streaming backend: the latency from writing the cloud that completes a
// frame to reading that frame's line, through pipes to the real CLI process (started once, fed one
// frame per iteration). One source, so every cloud completes a frame; Arg is the points per cloud.
//
//   BM_FuseLatency_LastCloudToLine/points
//
// The time is the round trip a frontend sees: its write, the CLI's read, parse, fusion, condensation,
// the frame's JSON and flush, and the frontend's read of the line.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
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

}  // namespace
}  // namespace contactfuse::bench
