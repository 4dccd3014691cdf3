// The record loop shared by the JSON Lines streams (fuse, generate, run): bounded line reading, blank
// lines skipped, records counted, and whatever a record's handler throws turned into one
// "INPUT:LINE: reason" line on the error stream, so that one bad record never ends a stream.
//
//   RecordStats read = read_records(in, "log.jsonl", {max_record_bytes}, err, [&](std::string_view record, std::size_t line) {
//     ...                      parse and use one record; throw InputError to reject it
//     return bool(out);        false: the output failed, stop reading
//   });
//
//   RecordStats read = read_records_pipelined(in, name, options, err, threads, make_work, apply);
//                              the same loop as a TBB pipeline: read (serial, in order) → work.parse(line)
//                              (parallel) → apply(work, line) (serial, in order), at most 4 × threads
//                              records in flight; messages, counts and everything apply sees are those
//                              of the serial loop, in the same order. threads == 1 is the serial loop,
//                              and so is a stream whose first 64 records are short (options).
//
// Thread-safety: one call per stream. read_records' handler runs on the calling thread; in the
// pipeline, parse runs on any thread of a private arena of `threads` threads (one Work per record in
// flight, so parse needs no locks) and apply on one thread at a time, in record order.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <limits>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include "contactfuse/ros/bag_topics.hpp"
#include "contactfuse/streams/fuse_stream.hpp"  // kDefaultMaxRecordBytes
#include "io/line_reader.hpp"

namespace contactfuse::cfl {
class Reader;
struct Chunk;
}  // namespace contactfuse::cfl
namespace contactfuse::rosbag_io {
struct Message;
}  // namespace contactfuse::rosbag_io

namespace contactfuse {

/// What the loop does with an exception from the handler other than InputError, FrameError and
/// std::bad_alloc (which it always reports).
enum class OtherRecordErrors {
  kPropagate,  ///< let it escape: the handler does not promise that such a record changed nothing
  kReject,  ///< report it and count the record as rejected, like an InputError
};

/// read_records_pipelined runs its first records serially and pipelines the rest only when they
/// average at least pipeline_min_record_bytes.
inline constexpr std::size_t kPipelineProbeRecords = 64;

struct RecordLoopOptions {
  std::size_t max_record_bytes = kDefaultMaxRecordBytes;  ///< longer lines are rejected unparsed
  OtherRecordErrors other_errors = OtherRecordErrors::kPropagate;
  /// Below this mean record length the pipeline costs more than parsing ahead saves. Chosen between
  /// the two streams measured (fuse, 2 threads, docs/benchmarks.md): 40-point clouds (1.3 KB a
  /// record) were 4-20 % slower pipelined, 400-point clouds (13 KB) 37 % faster; not swept.
  std::size_t pipeline_min_record_bytes = 4096;
};

struct RecordStats {
  std::size_t records = 0;  ///< non-blank lines read
  std::size_t rejected = 0;  ///< records skipped for a reason printed on the error stream
  std::size_t failed_frames = 0;  ///< records taken whose frame could not be built (FrameError, printed)
  bool write_failed = false;  ///< the handler reported a failed output; reading stopped there
  bool damaged = false;  ///< a .cfl log ended at damage (reported on the error stream)
};

/// Where a record is, for its messages: "INPUT:LINE" in a text log, "INPUT: chunk N (byte O)" in a .cfl
/// log, "INPUT: message N on TOPIC" in a ROS bag (N counts the mapped messages in bag-time order).
struct RecordPlace {
  const std::string& input;
  std::uint64_t number = 0;  ///< line or chunk, 1-based
  std::uint64_t offset = 0;  ///< chunk: byte offset of its header
  bool chunk = false;
  const std::string* topic = nullptr;  ///< a ROS bag's message: "INPUT: message N on TOPIC"
};
std::ostream& operator<<(std::ostream& out, const RecordPlace& place);

/// Handles one non-blank record of at most max_record_bytes (its 1-based line number alongside).
/// Returns false when its output has failed. Throws InputError to reject the record (which must
/// then have changed nothing), FrameError when the record was taken but its frame was lost.
using RecordHandler = std::function<bool(std::string_view record, std::size_t line)>;

/// Reads `in` to its end (a read error sets in.bad()), or until the handler returns false. A line
/// longer than options.max_record_bytes is consumed without being kept and rejected unparsed.
RecordStats read_records(std::istream& in, const std::string& input_name, const RecordLoopOptions& options,
                         std::ostream& err, const RecordHandler& handle);

/// One record through the loop's error policy: counts it, rejects it unparsed when too long, runs
/// `body` (which parses and uses it; false = the output failed) and reports what it throws. Returns
/// false when the output failed.
bool process_record(const std::string& input_name, std::size_t line_number, std::size_t length,
                    const RecordLoopOptions& options, std::ostream& err, RecordStats& stats,
                    const std::function<bool()>& body);

bool process_record(const RecordPlace& place, std::size_t length, const RecordLoopOptions& options, std::ostream& err,
                    RecordStats& stats, const std::function<bool()>& body);

/// Handles one chunk of a .cfl log (its payload valid during the call); the same contract as a
/// RecordHandler.
using ChunkHandler = std::function<bool(const cfl::Chunk& chunk)>;

/// The record loop over a .cfl log: every chunk through process_record's error policy (messages
/// "INPUT: chunk N (byte O): reason"), then, when the log ends at damage, "INPUT: byte O, chunk N: why"
/// and stats.damaged. The limit on a record is the reader's.
RecordStats read_chunks(cfl::Reader& reader, const std::string& input_name, const RecordLoopOptions& options,
                        std::ostream& err, const ChunkHandler& handle);

/// Handles one mapped message of a ROS bag (not kRejected: the loop rejects those); the contract of a
/// RecordHandler.
using BagHandler = std::function<bool(rosbag_io::Message& message)>;

/// The record loop over a ROS bag's mapped messages, in t order (io/ros_bag_io.hpp): the reader's
/// notes first, as "INPUT: warning: …"; messages "INPUT: message N on TOPIC: reason"; a damaged bag
/// read up to the damage and reported last (stats.damaged). Throws InputError when the bag cannot be
/// opened or a mapped topic has the wrong type.
RecordStats read_bag(const std::string& path, const BagTopicMap& topics, const std::string& input_name,
                     const RecordLoopOptions& options, std::ostream& err, const BagHandler& handle);

/// The serial loop over `reader`, lines counted on from `line_number`: at most max_records records.
/// True when it stopped at max_records (there may be more), false at the end of input or when the
/// output failed (stats.write_failed).
bool read_serially(LineReader& reader, std::size_t& line_number, const std::string& input_name,
                   const RecordLoopOptions& options, std::ostream& err, RecordStats& stats, const RecordHandler& handle,
                   std::size_t max_records);

/// Work: per-record state with `void parse(std::string_view line)` (throws to reject, like a
/// handler); make_work() -> std::unique_ptr<Work> makes one; apply(Work&, std::size_t line) -> bool
/// uses the parsed record (false: the output failed).
template <class Work, class MakeWork, class Apply>
RecordStats read_records_pipelined(std::istream& in, const std::string& input_name, const RecordLoopOptions& options,
                                   std::ostream& err, int threads, MakeWork&& make_work, Apply&& apply) {
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  if (arena.max_concurrency() <= 1) {
    const std::unique_ptr<Work> work = make_work();
    return read_records(in, input_name, options, err, [&](std::string_view line, std::size_t line_number) {
      work->parse(line);
      return apply(*work, line_number);
    });
  }
  RecordStats stats;
  LineReader reader(in, options.max_record_bytes);
  std::size_t line_number = 0;
  // The first records run serially; the pipeline takes over only when they are long enough for
  // parsing ahead to pay for handing records between threads (see pipeline_min_record_bytes).
  {
    const std::unique_ptr<Work> work = make_work();
    std::size_t probed_bytes = 0;
    const RecordHandler serial = [&](std::string_view line, std::size_t n) {
      probed_bytes += line.size();
      work->parse(line);
      return apply(*work, n);
    };
    if (!read_serially(reader, line_number, input_name, options, err, stats, serial, kPipelineProbeRecords))
      return stats;  // the input ended, or the output failed
    if (probed_bytes < options.pipeline_min_record_bytes * kPipelineProbeRecords) {
      read_serially(reader, line_number, input_name, options, err, stats, serial,
                    std::numeric_limits<std::size_t>::max());
      return stats;
    }
  }
  struct Token {
    std::string line;
    std::size_t line_number = 0, length = 0;
    std::unique_ptr<Work> work;
    std::exception_ptr error;
  };
  const std::size_t in_flight = 4 * static_cast<std::size_t>(arena.max_concurrency());
  // Tokens leave the last (in-order) stage in order, so the ones alive are consecutive and token k
  // can take ring place k mod in_flight.
  std::vector<std::unique_ptr<Token>> ring;
  for (std::size_t i = 0; i < in_flight; ++i) ring.push_back(std::make_unique<Token>(Token{{}, 0, 0, make_work(), {}}));
  std::size_t sequence = 0;
  std::atomic<bool> stop{false};  // the output failed: read no further
  const auto too_long = [&](const Token& t) { return t.length > options.max_record_bytes; };
  arena.execute([&] {
    tbb::parallel_pipeline(
        in_flight,
        tbb::make_filter<void, Token*>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& control) -> Token* {
          Token& t = *ring[sequence % in_flight];
          for (;;) {
            if (stop.load() || !reader.next(t.line, t.length)) {
              control.stop();
              return nullptr;
            }
            ++line_number;
            if (too_long(t) || !blank_line(t.line)) break;  // blank lines are not records
          }
          t.line_number = line_number, t.error = nullptr;
          ++sequence;
          return &t;
        }) & tbb::make_filter<Token*, Token*>(tbb::filter_mode::parallel, [&](Token* t) {
          if (too_long(*t) || stop.load()) return t;
          try {
            t->work->parse(t->line);
          } catch (...) {  // reported in order, by the last stage
            t->error = std::current_exception();
          }
          return t;
        }) & tbb::make_filter<Token*, void>(tbb::filter_mode::serial_in_order, [&](Token* t) {
          if (stop.load()) return;
          const bool ok = process_record(input_name, t->line_number, t->length, options, err, stats, [&] {
            if (t->error) std::rethrow_exception(t->error);
            return apply(*t->work, t->line_number);
          });
          if (!ok) stop = true;
        }));
  });
  return stats;
}  // NOLINT(clang-analyzer-cplusplus.NewDeleteLeaks): a false report; `ring`'s unique_ptrs own every Token

}  // namespace contactfuse
