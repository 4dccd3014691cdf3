// The record loop shared by fuse, generate and run (src/streams/record_loop.hpp), driven with a scripted
// handler: what it counts, what it prints, and when it stops.
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "contactfuse/core/types.hpp"
#include "streams/record_loop.hpp"

namespace contactfuse {
namespace {

/// A handler that acts on the record's text: "input" throws InputError, "frame" FrameError,
/// "memory" bad_alloc, "other" a runtime_error, "stop" reports a failed output; anything else is taken.
struct Script {
  std::vector<std::pair<std::string, std::size_t>> seen;  // records handed over, with their lines
  RecordHandler handler() {
    return [this](std::string_view record, std::size_t line) {
      seen.emplace_back(std::string(record), line);
      if (record == "input") throw InputError("bad input");
      if (record == "frame") throw FrameError("frame lost");
      if (record == "memory") throw std::bad_alloc();
      if (record == "other") throw std::runtime_error("disk on fire");
      return record != "stop";
    };
  }
};

TEST(RecordLoop, CountsReportsAndSkipsBlankLines) {
  std::istringstream in("a\n\n  \t\ninput\r\nframe\nmemory\nb");
  std::ostringstream err;
  Script script;
  const RecordStats s = read_records(in, "in.jsonl", {}, err, script.handler());
  EXPECT_EQ(s.records, 5u) << "blank and whitespace-only lines are not records";
  EXPECT_EQ(s.rejected, 2u) << "InputError and bad_alloc reject the record";
  EXPECT_EQ(s.failed_frames, 1u);
  EXPECT_FALSE(s.write_failed);
  EXPECT_EQ(err.str(),
            "in.jsonl:4: bad input\n"
            "in.jsonl:5: frame lost\n"
            "in.jsonl:6: out of memory reading this 6-byte record; it changed nothing\n");
  ASSERT_EQ(script.seen.size(), 5u);
  EXPECT_EQ(script.seen[1], (std::pair<std::string, std::size_t>{"input", 4})) << "the '\\r' of CRLF is dropped";
  EXPECT_EQ(script.seen[4], (std::pair<std::string, std::size_t>{"b", 7})) << "a last line without a newline counts";
}

TEST(RecordLoop, OtherErrorsEscapeOrRejectAsAsked) {
  {
    std::istringstream in("a\nother\nb\n");
    std::ostringstream err;
    Script script;
    EXPECT_THROW(read_records(in, "in", {}, err, script.handler()), std::runtime_error);
    EXPECT_EQ(script.seen.size(), 2u) << "nothing is read after the escape";
  }
  std::istringstream in("a\nother\nb\n");
  std::ostringstream err;
  Script script;
  RecordLoopOptions options;
  options.other_errors = OtherRecordErrors::kReject;
  const RecordStats s = read_records(in, "in", options, err, script.handler());
  EXPECT_EQ(s.records, 3u);
  EXPECT_EQ(s.rejected, 1u);
  EXPECT_EQ(err.str(), "in:2: disk on fire\n");
  EXPECT_EQ(script.seen.size(), 3u) << "the next record is read";
}

TEST(RecordLoop, AFailedOutputStopsReading) {
  std::istringstream in("a\nstop\nb\nc\n");
  std::ostringstream err;
  Script script;
  const RecordStats s = read_records(in, "in", {}, err, script.handler());
  EXPECT_TRUE(s.write_failed);
  EXPECT_EQ(s.records, 2u);
  EXPECT_EQ(script.seen.size(), 2u);
  EXPECT_TRUE(err.str().empty()) << "the caller says how the output failed: " << err.str();
}

TEST(RecordLoop, OverlongRecordsAreRejectedUnseen) {
  RecordLoopOptions options;
  options.max_record_bytes = 8;
  std::istringstream in("12345678\n123456789\n" + std::string(100, ' ') + "\n12345678 \r\nok\n");
  std::ostringstream err;
  Script script;
  const RecordStats s = read_records(in, "in", options, err, script.handler());
  EXPECT_EQ(s.records, 5u) << "an overlong line of spaces is still a record: it is never looked at";
  EXPECT_EQ(s.rejected, 3u);
  EXPECT_EQ(err.str(),
            "in:2: record is 9 bytes; the limit is 8 (--max-record-mib)\n"
            "in:3: record is 100 bytes; the limit is 8 (--max-record-mib)\n"
            "in:4: record is 9 bytes; the limit is 8 (--max-record-mib)\n");
  ASSERT_EQ(script.seen.size(), 2u) << "the handler sees only records within the limit";
  EXPECT_EQ(script.seen[0].first, "12345678") << "exactly the limit is fine";
  EXPECT_EQ(script.seen[1].first, "ok");
}

/// The pipelined loop's work: parse throws for "input", "memory" and "other" (in the parallel stage);
/// apply throws FrameError for "frame" and reports a failed output for "stop".
struct PipelineWork {
  std::string parsed;
  void parse(std::string_view line) {
    if (line == "input") throw InputError("bad input");
    if (line == "memory") throw std::bad_alloc();
    if (line == "other") throw std::runtime_error("disk on fire");
    parsed.assign(line);
  }
};

struct PipelineRun {
  RecordStats stats;
  std::string err;
  std::vector<std::pair<std::string, std::size_t>> applied;
};

PipelineRun run_pipelined(const std::string& text, int threads, RecordLoopOptions options = {}) {
  std::istringstream in(text);
  std::ostringstream err;
  PipelineRun run;
  run.stats = read_records_pipelined<PipelineWork>(
      in, "in", options, err, threads, [] { return std::make_unique<PipelineWork>(); },
      [&](PipelineWork& work, std::size_t line) {
        run.applied.emplace_back(work.parsed, line);
        if (work.parsed == "frame") throw FrameError("frame lost");
        return work.parsed != "stop";
      });
  run.err = err.str();
  return run;
}

TEST(RecordLoop, PipelinedLoopSeesAndSaysWhatTheSerialLoopDoes) {
  // Thousands of records of every kind, blank and overlong lines among them: the pipeline on 2
  // threads (8 records in flight) applies the same records in the same order, with the same
  // messages and counts.
  std::mt19937 rng(5);
  const std::vector<std::string> kinds{"a", "b", "input", "frame", "memory", "other", "", "  ", "123456789012"};
  std::string text;
  for (int i = 0; i < 3000; ++i) text += kinds[rng() % kinds.size()] + (i % 7 == 0 ? "\r\n" : "\n");
  RecordLoopOptions options;
  options.max_record_bytes = 10;
  options.other_errors = OtherRecordErrors::kReject;
  const PipelineRun serial = run_pipelined(text, 1, options);
  options.pipeline_min_record_bytes = 0;  // pipelined after the first 64 records, however short
  EXPECT_GT(serial.stats.rejected, 500u);
  EXPECT_GT(serial.stats.failed_frames, 100u);
  EXPECT_GT(serial.applied.size(), 1000u);
  for (const int threads : {2}) {
    const PipelineRun parallel = run_pipelined(text, threads, options);
    EXPECT_EQ(parallel.stats.records, serial.stats.records) << threads;
    EXPECT_EQ(parallel.stats.rejected, serial.stats.rejected) << threads;
    EXPECT_EQ(parallel.stats.failed_frames, serial.stats.failed_frames) << threads;
    EXPECT_EQ(parallel.err, serial.err) << threads;
    EXPECT_EQ(parallel.applied, serial.applied) << threads;
  }
  options.pipeline_min_record_bytes = 4096;  // these short records stay in the serial loop
  const PipelineRun probed = run_pipelined(text, 2, options);
  EXPECT_EQ(probed.err, serial.err);
  EXPECT_EQ(probed.applied, serial.applied);
}

TEST(RecordLoop, PipelinedLoopStopsWhereTheOutputFailedAndLetsOtherErrorsEscape) {
  std::string text;
  for (int i = 0; i < 500; ++i) text += i == 100 ? "stop\n" : "a\n";
  RecordLoopOptions pipelined;
  pipelined.pipeline_min_record_bytes = 0;
  for (const int threads : {1, 2}) {
    const PipelineRun run = run_pipelined(text, threads, pipelined);
    EXPECT_TRUE(run.stats.write_failed) << threads;
    EXPECT_EQ(run.stats.records, 101u) << threads << ": records read ahead are not counted";
    EXPECT_EQ(run.applied.size(), 101u) << threads << ": nothing is applied after the failure";
  }
  std::string escape;
  for (int i = 0; i < 500; ++i) escape += i == 200 ? "other\n" : "a\n";
  for (const int threads : {1, 2}) {
    std::istringstream in(escape);
    std::ostringstream err;
    std::size_t applied = 0;
    EXPECT_THROW(read_records_pipelined<PipelineWork>(
                     in, "in", pipelined, err, threads, [] { return std::make_unique<PipelineWork>(); },
                     [&](PipelineWork&, std::size_t) { return ++applied, true; }),
                 std::runtime_error);
    EXPECT_EQ(applied, 200u) << threads << ": nothing after the record that threw is applied";
  }
}

}  // namespace
}  // namespace contactfuse
