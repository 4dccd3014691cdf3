// How long rejecting a hostile record takes against its size: each class must stay linear (issue 13,
// "slow input"). Google Benchmark fits the complexity over sizes 2^16 to 2^22 bytes (->Complexity):
// a fit of O(N) with a flat per-byte cost is the pass; O(N^2) would show as a growing per-byte cost.
//
//   BM_Reject_FuseRecord<kind>/N    one fuse-input record of N bytes, rejected by the parser
//   BM_Reject_SensorRecord<kind>/N  one sensor-log record of N bytes, rejected by the parser
// Each kind's _BigO line is its cost a byte and _RMS how far the sizes stray from a straight line.
//
// Kinds: 0 a NaN at the end of a long points array, 1 deep nesting, 2 a long unterminated string,
// 3 a likelihood out of range at the end (rejected after the whole record was read).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "io/fuse_record_parser.hpp"
#include "io/sensor_log.hpp"

namespace contactfuse {
namespace {

std::string hostile(int kind, std::size_t bytes, bool sensor) {
  std::string s = sensor ? R"({"t": 0, "type": "points", "points": [)" : R"({"t": 0, "source": "a", "points": [)";
  switch (kind) {
    case 0:
      while (s.size() < bytes) s += "[0.1, 0.2, 0.3],";
      s += sensor ? "[NaN, 0, 0]]}" : "[NaN, 0, 0]], \"likelihood\": 0.5}";
      break;
    case 1:
      s.resize(bytes / 2, '[');
      s.append(bytes / 2, ']');
      s += "]}";
      break;
    case 2:
      s += "\"";
      s.append(bytes, 'x');
      break;
    default:
      while (s.size() < bytes) s += "[0.1, 0.2, 0.3],";
      s += sensor ? "[0, 0, 0]], \"frame\": \"sideways\"}" : "[0, 0, 0]], \"likelihood\": 7}";
  }
  return s;
}

template <int kKind>
void BM_Reject_FuseRecord(benchmark::State& state) {
  const std::string line = hostile(kKind, static_cast<std::size_t>(state.range(0)), false);
  FuseRecordParser parser;
  FuseRecord record;
  for (auto _ : state) {
    try {
      parser.parse(line, record);
      state.SkipWithError("a hostile record was accepted");
    } catch (const InputError&) {
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * line.size()));
  state.SetComplexityN(static_cast<std::int64_t>(line.size()));
}
BENCHMARK_TEMPLATE(BM_Reject_FuseRecord, 0)->RangeMultiplier(4)->Range(1 << 16, 1 << 22)->Complexity(benchmark::oN);
BENCHMARK_TEMPLATE(BM_Reject_FuseRecord, 1)->RangeMultiplier(4)->Range(1 << 16, 1 << 22)->Complexity(benchmark::oN);
BENCHMARK_TEMPLATE(BM_Reject_FuseRecord, 2)->RangeMultiplier(4)->Range(1 << 16, 1 << 22)->Complexity(benchmark::oN);
BENCHMARK_TEMPLATE(BM_Reject_FuseRecord, 3)->RangeMultiplier(4)->Range(1 << 16, 1 << 22)->Complexity(benchmark::oN);

template <int kKind>
void BM_Reject_SensorRecord(benchmark::State& state) {
  static const RobotDescription robot = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const std::string line = hostile(kKind, static_cast<std::size_t>(state.range(0)), true);
  SensorRecord record;
  for (auto _ : state) {
    try {
      parse_sensor_record(line, robot.sensors, "", record);
      state.SkipWithError("a hostile record was accepted");
    } catch (const InputError&) {
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * line.size()));
  state.SetComplexityN(static_cast<std::int64_t>(line.size()));
}
BENCHMARK_TEMPLATE(BM_Reject_SensorRecord, 0)->RangeMultiplier(4)->Range(1 << 16, 1 << 22)->Complexity(benchmark::oN);
BENCHMARK_TEMPLATE(BM_Reject_SensorRecord, 1)->RangeMultiplier(4)->Range(1 << 16, 1 << 22)->Complexity(benchmark::oN);
BENCHMARK_TEMPLATE(BM_Reject_SensorRecord, 2)->RangeMultiplier(4)->Range(1 << 16, 1 << 22)->Complexity(benchmark::oN);
BENCHMARK_TEMPLATE(BM_Reject_SensorRecord, 3)->RangeMultiplier(4)->Range(1 << 16, 1 << 22)->Complexity(benchmark::oN);

}  // namespace
}  // namespace contactfuse
