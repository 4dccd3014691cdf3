// The in-process stream for as long as it takes to show memory is flat: scripts/soak.sh runs it (and
// `contactfuse run` on a long log); the CTest soak.memory_is_flat runs both at test size.
//
//   contactfuse_soak_stream FRAMES [THREADS=1]
//
// Four sources deliver a cloud each per frame (tactile 64 points, force-torque 400, support 200,
// null 100, as BM_Stream_Integrator) around a contact that wanders 4 cm out and back every 400
// frames, so voxels are made, expire (the integrator's 1 s timeout, 1 ms a cloud) and come back;
// contacts are tracked (events on). Every frame is written as the CLI writes it into a digest.
// The resident set size is sampled 100 times; the last line is the verdict:
//   soak: FRAMES frames in S s (R frames/s), RSS at 10 % A MiB, at the end B MiB, peak C MiB,
//   growth G MiB; frames digest D
// Exit 1 when the RSS at the end exceeds that at 10 % by more than 2 MiB and 2 % (the allocator's
// noise; RELIABILITY.md, "Long runs"), 2 on bad arguments.
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "bench_inputs.hpp"
#include "contactfuse/core/integrator.hpp"
#include "io/frame_writer.hpp"

namespace {

using namespace contactfuse;
using bench::four_source_frame;

/// The resident set size now [KiB], from /proc/self/statm.
double rss_kib() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<double>(::sysconf(_SC_PAGESIZE)) / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  char* end = nullptr;
  const long long frames = argc >= 2 ? std::strtoll(argv[1], &end, 10) : 0;
  const int threads = argc >= 3 ? std::atoi(argv[2]) : 1;
  if (argc < 2 || argc > 3 || *end != '\0' || frames < 100 || threads < 0) {
    std::fprintf(stderr, "usage: contactfuse_soak_stream FRAMES (>= 100) [THREADS=1]\n");
    return 2;
  }
  IntegratorConfig config;
  config.threads = threads;
  config.tracking.enabled = true;
  Integrator integrator(config);
  integrator.declare_sources({"tactile", "force_torque", "simulator", "free_space"});
  // 200 frames of clouds made once (making them is not what is soaked), walked out and back: the
  // contact moves 0.2 mm a frame, 4 cm out and back every 400 frames.
  std::mt19937_64 rng(1);
  std::vector<std::array<HypothesisCloud, 4>> pool;
  for (int k = 0; k < 200; ++k) {
    const double cx = 0.4 + 0.0002 * k;
    pool.push_back(four_source_frame(rng, cx));
  }
  std::string line;
  std::uint64_t digest = 1469598103934665603ull;  // FNV-1a 64 over every frame's JSON line
  const long long every = frames / 100;
  double rss_at_10 = 0, peak = 0, t = 0;
  const auto start = std::chrono::steady_clock::now();
  for (long long f = 1; f <= frames; ++f) {
    const long long phase = f % 400;
    std::array<HypothesisCloud, 4>& clouds = pool[static_cast<std::size_t>(phase < 200 ? phase : 399 - phase)];
    for (HypothesisCloud& c : clouds) {
      c.t_s = (t += 0.001);
      // Whichever cloud completes a frame, every frame is hashed.
      if (const std::optional<Frame> frame = integrator.add_cloud(c)) {
        line.clear();
        append_frame_json(line, *frame, true);
        for (const char ch : line) digest = (digest ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
      }
    }
    if (f % every == 0) {
      const double rss = rss_kib();
      peak = std::max(peak, rss);
      if (f == 10 * every) rss_at_10 = rss;
      std::printf("%lld,%.0f\n", f, rss);
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double rss_end = rss_kib();
  const double growth = rss_end - rss_at_10;
  std::printf(
      "soak: %lld frames in %.1f s (%.0f frames/s), RSS at 10 %% %.1f MiB, at the end %.1f MiB, peak %.1f MiB, "
      "growth %.2f MiB; frames digest %016llx\n",
      frames, seconds, static_cast<double>(frames) / seconds, rss_at_10 / 1024, rss_end / 1024, peak / 1024,
      growth / 1024, static_cast<unsigned long long>(digest));
  const bool flat = growth <= 2048.0 || growth <= 0.02 * rss_at_10;
  if (!flat) std::printf("soak: FAILED: memory grew after the warm-up\n");
  return flat ? 0 : 1;
}
