// End-to-end rates: the Integrator on a steady multi-source stream (frames/s), and the JSON Lines
// front end (records/s), which bounds what `contactfuse fuse` can do on text logs.
//
//   Stream   four sources (tactile 64 points, force-torque 400, support 200, null 100) deliver a cloud
//            each per frame around a moving contact; each iteration is one frame: 4 clouds fused, one
//            expiry and one cluster condensation
//   ChangedComponents  the same stream, measured rather than timed: the share of each frame's
//            candidates that lie in a component a frame changed (a candidate added, removed or whose
//            fused H moved, or a removed one's neighbour). Re-clustering only changed components
//            cannot save more than the rest (docs/benchmarks.md, issue 10's incremental item).
//   Parse    one 400-point cloud record (17 significant digits) parsed from text: the simdjson fast
//            path `fuse` uses, and the nlohmann reference parser it falls back to for bad records
#include <benchmark/benchmark.h>

#include <map>
#include <random>
#include <sstream>

#include "bench_inputs.hpp"
#include "contactfuse/core/integrator.hpp"
#include "fusion/union_find.hpp"
#include "grid/morton.hpp"
#include "io/frame_writer.hpp"
#include "io/fuse_log.hpp"
#include "io/fuse_record_parser.hpp"

namespace contactfuse::bench {
namespace {

/// A small pool of pre-made frames of the stream, so that generating input is not timed.
std::vector<std::array<HypothesisCloud, 4>> stream_frames() {
  std::mt19937_64 rng(1);
  std::vector<std::array<HypothesisCloud, 4>> frames;
  for (int f = 0; f < 32; ++f) {
    const double cx = 0.4 + 0.001 * f;
    frames.push_back(four_source_frame(rng, cx));
  }
  return frames;
}

void BM_Stream_Integrator(benchmark::State& state) {
  IntegratorConfig config;
  config.threads = static_cast<int>(state.range(0));
  Integrator integrator(config);
  integrator.declare_sources({"tactile", "force_torque", "simulator", "free_space"});
  std::vector<std::array<HypothesisCloud, 4>> frames = stream_frames();
  double t = 0.0;
  std::size_t f = 0, contacts = 0;
  for (auto _ : state) {
    auto& clouds = frames[f++ % frames.size()];
    std::optional<Frame> frame;
    for (auto& c : clouds) {
      c.t_s = (t += 0.001);
      frame = integrator.add_cloud(c);
    }
    contacts += frame ? frame->contacts.size() : 0;
    benchmark::DoNotOptimize(frame);
  }
  state.SetItemsProcessed(state.iterations());  // frames
  state.counters["contacts/frame"] = static_cast<double>(contacts) / static_cast<double>(state.iterations());
  state.counters["voxels"] = static_cast<double>(integrator.space().voxel_count());
}
BENCHMARK(BM_Stream_Integrator)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMicrosecond);

void BM_Stream_ChangedComponents(benchmark::State& state) {
  IntegratorConfig config;
  config.threads = 1;
  Integrator integrator(config);
  integrator.declare_sources({"tactile", "force_torque", "simulator", "free_space"});
  std::vector<std::array<HypothesisCloud, 4>> frames = stream_frames();
  const double tau = config.condensation.effective_threshold();
  double t = 0.0;
  std::size_t f = 0, measured = 0;
  double candidates = 0.0, in_changed = 0.0, changed_frames = 0.0;
  std::map<std::uint64_t, double> before;  // candidate code → H, the previous frame
  for (auto _ : state) {
    for (auto& c : frames[f % frames.size()]) {
      c.t_s = (t += 0.001);
      benchmark::DoNotOptimize(integrator.add_cloud(c));
    }
    ++f;
    std::map<std::uint64_t, double> now;
    for (const auto& v : integrator.space().voxels())
      if (v.candidate && v.fused_likelihood >= tau)
        now.emplace(kernels::encode_morton(v.index.x, v.index.y, v.index.z), v.fused_likelihood);
    std::vector<std::uint64_t> codes;
    for (const auto& [code, h] : now) codes.push_back(code);
    std::vector<std::uint32_t> roots(codes.size());
    kernels::label_26_connected(codes, roots);
    std::map<std::uint32_t, std::size_t> size_of;
    for (const std::uint32_t r : roots) ++size_of[r];
    std::map<std::uint32_t, bool> changed;
    std::map<std::uint64_t, std::size_t> index;
    for (std::size_t i = 0; i < codes.size(); ++i) index[codes[i]] = i;
    for (std::size_t i = 0; i < codes.size(); ++i) {
      const auto it = before.find(codes[i]);
      if (it == before.end() || it->second != now[codes[i]]) changed[roots[i]] = true;
    }
    for (const auto& [code, h] : before) {  // a removed candidate changes the components around it
      if (now.count(code) != 0) continue;
      const kernels::VoxelIndex k = kernels::decode_morton(code);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz)
            if (const auto n = index.find(kernels::encode_morton(k.x + dx, k.y + dy, k.z + dz)); n != index.end())
              changed[roots[n->second]] = true;
    }
    if (f > frames.size()) {  // past the warm-up of the first pool round
      ++measured;
      candidates += static_cast<double>(codes.size());
      for (const auto& [root, yes] : changed) in_changed += static_cast<double>(size_of[root]);
      changed_frames += changed.empty() ? 0.0 : 1.0;
    }
    before.swap(now);
  }
  const double frames_measured = static_cast<double>(std::max<std::size_t>(measured, 1));
  state.counters["candidates/frame"] = candidates / frames_measured;
  state.counters["changed_share"] = candidates > 0.0 ? in_changed / candidates : 0.0;
  state.counters["frames_with_change"] = changed_frames / frames_measured;
}
BENCHMARK(BM_Stream_ChangedComponents)->Iterations(400)->Unit(benchmark::kMicrosecond);

std::string cloud_record_text() {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::ostringstream line;
  line.precision(17);
  line << R"({"t": 0.25, "source": "force_torque", "points": [)";
  for (int i = 0; i < 400; ++i) line << (i ? "," : "") << '[' << u(rng) << ',' << u(rng) << ',' << u(rng) << ']';
  line << R"(], "likelihood": 0.0025})";
  return line.str();
}

void BM_Parse_CloudRecord_Simdjson(benchmark::State& state) {
  const std::string text = cloud_record_text();
  FuseRecordParser parser;
  FuseRecord record;
  if (!parser.parse_fast(text, record)) state.SkipWithError("the fast path must take this record");
  for (auto _ : state) {
    parser.parse(text, record);
    benchmark::DoNotOptimize(record.cloud.x_m.data());
  }
  state.SetItemsProcessed(state.iterations());  // records
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_Parse_CloudRecord_Simdjson)->Unit(benchmark::kMicrosecond);

void BM_Parse_CloudRecord_Nlohmann(benchmark::State& state) {
  const std::string text = cloud_record_text();
  FuseRecord record;
  for (auto _ : state) {
    parse_fuse_record(text, record);
    benchmark::DoNotOptimize(record.cloud.x_m.data());
  }
  state.SetItemsProcessed(state.iterations());  // records
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_Parse_CloudRecord_Nlohmann)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace contactfuse::bench
