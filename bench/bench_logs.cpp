// Parse throughput of one hypothesis-cloud log in its two formats (issue 11): how fast records reach
// the integrator from JSON Lines (simdjson fast path, what `fuse` uses) and from .cfl (decoded in
// place), in bytes of the input per second and records per second. Nothing is fused: this is the
// front end alone. The log: 2 000 clouds of a four-source stream (64, 400, 200 and 100 points,
// likelihoods in (0, 1), the force-torque source with forces), 17 significant digits as generators
// write them.
//
//   Jsonl         every line through FuseRecordParser into a FuseRecord (vectors filled)
//   Cfl/stored    every chunk of an in-memory .cfl through the reader's checks (XXH3, sizes,
//                 padding) and decode_fuse_chunk: spans into the buffer, nothing copied
//   Cfl/zstd      the same with zstd level 3 chunks, unpacked into the reader's buffer
//   CflFile       stored chunks read from a file (Reader::open, what `fuse FILE.cfl` does), the
//                 file in the page cache: one copy a chunk into the reader's buffer
//   CflStream     the same bytes from a stream in memory (standard input's path)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>

#include "io/cfl_reader.hpp"
#include "io/cfl_records.hpp"
#include "io/cfl_writer.hpp"
#include "io/frame_writer.hpp"
#include "io/fuse_record_parser.hpp"

namespace contactfuse::bench {
namespace {

constexpr std::size_t kLimit = std::size_t{64} << 20;

std::vector<HypothesisCloud> stream_log(std::size_t records) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> d(0.0, 0.01);
  std::uniform_real_distribution<double> p(0.0, 1.0);
  const struct {
    const char* source;
    std::size_t n;
    bool force;
  } sources[] = {
      {"tactile", 64, false}, {"force_torque", 400, true}, {"simulator", 200, false}, {"free_space", 100, false}};
  std::vector<HypothesisCloud> out;
  for (std::size_t k = 0; k < records; ++k) {
    const auto& s = sources[k % 4];
    HypothesisCloud c;
    c.source = s.source;
    c.t_s = 0.001 * static_cast<double>(k);
    for (std::size_t i = 0; i < s.n; ++i) {
      if (s.force)
        c.push_back(0.4 + d(rng), 0.1 + d(rng), 0.3 + d(rng), p(rng), d(rng), d(rng), -4 + d(rng));
      else
        c.push_back(0.4 + d(rng), 0.1 + d(rng), 0.3 + d(rng), p(rng));
    }
    out.push_back(std::move(c));
  }
  return out;
}

const std::vector<HypothesisCloud>& clouds() {
  static const std::vector<HypothesisCloud> log = stream_log(2000);
  return log;
}

std::string jsonl_text() {
  std::string text;
  for (const HypothesisCloud& c : clouds()) append_cloud_json(text, c);
  return text;
}

std::string cfl_bytes(int zstd_level) {
  std::ostringstream out;
  cfl::Writer writer(out, cfl::Content::kClouds, {zstd_level});
  for (const HypothesisCloud& c : clouds()) writer.cloud(c);
  return out.str();
}

void count(benchmark::State& state, std::size_t bytes) {
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * clouds().size()));
  state.counters["input_MB"] = static_cast<double>(bytes) / 1e6;
}

void BM_ParseLog_Jsonl(benchmark::State& state) {
  const std::string text = jsonl_text();
  std::vector<std::string_view> lines;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t end = text.find('\n', at);
    lines.emplace_back(text.data() + at, end - at);
    at = end + 1;
  }
  FuseRecordParser parser;
  FuseRecord record;
  for (auto _ : state) {
    std::size_t points = 0;
    for (std::string_view line : lines) {
      parser.parse(line, record);
      points += record.cloud.size();
    }
    benchmark::DoNotOptimize(points);
  }
  count(state, text.size());
}
BENCHMARK(BM_ParseLog_Jsonl)->Unit(benchmark::kMillisecond);

std::size_t read_cfl(cfl::Reader& reader) {
  cfl::Chunk chunk;
  FuseRecordView record;
  std::size_t points = 0;
  while (reader.next(chunk)) {
    cfl::decode_fuse_chunk(chunk, record);
    points += record.cloud.size();
    benchmark::DoNotOptimize(record.cloud.x_m.data());
  }
  return points;
}

void BM_ParseLog_Cfl(benchmark::State& state) {
  const std::string bytes = cfl_bytes(static_cast<int>(state.range(0)));
  const auto* p = reinterpret_cast<const std::byte*>(bytes.data());
  const std::vector<std::byte> buffer(p, p + bytes.size());
  for (auto _ : state) {
    // from_bytes takes its buffer by value: making and freeing the copy is not parsing.
    state.PauseTiming();
    auto reader = std::make_unique<cfl::Reader>(cfl::Reader::from_bytes(buffer, "bench.cfl", kLimit));
    state.ResumeTiming();
    benchmark::DoNotOptimize(read_cfl(*reader));
    state.PauseTiming();
    reader.reset();
    state.ResumeTiming();
  }
  count(state, bytes.size());
}
BENCHMARK(BM_ParseLog_Cfl)->Arg(0)->Arg(3)->ArgName("zstd")->Unit(benchmark::kMillisecond);

void BM_ParseLog_CflFile(benchmark::State& state) {
  // Before 0.3.0 a file was memory-mapped instead (docs/benchmarks.md, "Tried and dropped").
  const std::string bytes = cfl_bytes(0);
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "contactfuse_bench_log.cfl";
  {
    std::ofstream f(path, std::ios::binary);
    f << bytes;
  }
  for (auto _ : state) {
    cfl::Reader reader = cfl::Reader::open(path.string(), kLimit);
    benchmark::DoNotOptimize(read_cfl(reader));
  }
  std::filesystem::remove(path);
  count(state, bytes.size());
}
BENCHMARK(BM_ParseLog_CflFile)->Unit(benchmark::kMillisecond);

void BM_ParseLog_CflStream(benchmark::State& state) {
  // Standard input's path: the same bytes read chunk by chunk from a stream (making the stream is not
  // timed), against BM_ParseLog_Cfl's bytes in memory and BM_ParseLog_CflFile's file.
  const std::string bytes = cfl_bytes(0);
  for (auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores): the benchmark loop
    state.PauseTiming();
    auto in = std::make_unique<std::istringstream>(bytes);
    state.ResumeTiming();
    cfl::Reader reader = cfl::Reader::from_stream(*in, "bench.cfl", kLimit);
    benchmark::DoNotOptimize(read_cfl(reader));
  }
  count(state, bytes.size());
}
BENCHMARK(BM_ParseLog_CflStream)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace contactfuse::bench
