// contactfuse — many sensor logs through `run` at once: the batch reprocessing of an archive.
//
//   std::vector<std::string> logs = list_logs({"archive/", "extra.jsonl"});   directories: their *.jsonl
//   logs = shard_logs(logs, {index, count});                                  this machine's share
//   BatchSummary s = run_logs(logs, model, config, options);                  OUT/<name>.frames.jsonl each
//
// Each log is an independent task with its own GeneratorSet and Integrator (one thread each), so a
// log's frames are byte for byte what `contactfuse run LOG` writes, whatever the number of threads
// and whichever logs share the batch; the logs run in parallel in the caller's thread count. A log's
// frames go to a temporary name in the output folder and are renamed when complete (a frames file
// of the same name from an earlier batch is removed first), so a killed or failed log leaves no file
// that looks finished. A log that cannot be read or written is reported and the batch
// goes on with the others.
//
// Sharding (`--shard I/N`, for a Slurm job array or any other set of machines): the logs, sorted by
// path, are dealt round robin; shard I takes those at positions k with k mod N = I. Every shard of
// one list therefore sees the same split, and the shards together take every log exactly once.
//
// Resuming (`run --resume`, docs/batch.md "Resuming"): each finished log's summary entry is appended
// to a journal as it finishes, with a receipt (the log's size and modification time, the frames
// file's size and XXH3-64). A batch killed at any point (kill -9, a lost node) is resumed by reading
// the journal and the summary back (read_batch_progress) and passing them as `resume`: a log whose
// entry still verifies against its files is carried over, every other one runs again, and each log
// is in the summary once.
// Thread-safety: run_logs() may be called from any thread; `progress` and `report` are called from
// the worker threads, one call at a time.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "contactfuse/io/run_config.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/streams/generate_stream.hpp"

namespace contactfuse {

struct LogShard {
  std::size_t index = 0;  ///< in [0, count)
  std::size_t count = 1;  ///< ≥ 1
};

/// Parses "I/N" (0 ≤ I < N). Throws InputError naming the text otherwise.
[[nodiscard]] LogShard parse_shard(const std::string& text);

/// Files as given; a directory stands for every regular file directly inside it whose name ends in
/// ".jsonl" or ".cfl" (a frames output, "*.frames.jsonl", is not a log and is left out). The result is sorted by
/// path with duplicates removed. Throws InputError naming an input that does not exist, a directory
/// without logs, or two logs whose outputs would have the same name.
[[nodiscard]] std::vector<std::string> list_logs(const std::vector<std::string>& inputs);

/// The logs of one shard, in their order. Throws InputError for index ≥ count or count 0.
[[nodiscard]] std::vector<std::string> shard_logs(const std::vector<std::string>& logs, LogShard shard);

/// "DIR/a/b.jsonl", "DIR/a/b.cfl" and "DIR/a/b.bag" → "b.frames.jsonl"; another name gets ".frames.jsonl" appended.
[[nodiscard]] std::string frames_file_name(const std::string& log);

/// What makes a finished log's output checkable by a later run: the log as it was read and the frames
/// file as it was written. All zero for a log without output.
struct OutputReceipt {
  std::uint64_t log_bytes = 0;
  std::int64_t log_mtime_ns = 0;  ///< the log's modification time, ns since the epoch
  std::uint64_t frames_bytes = 0;
  std::uint64_t frames_xxh3 = 0;  ///< XXH3-64 of the frames file (`xxhsum -H3`)
  friend bool operator==(const OutputReceipt&, const OutputReceipt&) = default;
};

struct BatchLogResult {
  std::string log;  ///< as listed
  std::string output;  ///< the frames file written (empty when none was)
  GenerateStats stats;
  OutputReceipt receipt;
  bool resumed = false;  ///< carried over from an earlier run of the batch (BatchRunOptions::resume), not run
  std::string error;  ///< why the log could not be read or its output written; empty otherwise
  double seconds = 0;  ///< wall time of this log
  bool interrupted = false;  ///< BatchRunOptions::stop was set before it ended: no output
  /// "ok", "rejected" (some records skipped), "failed" (some generator failed), "damaged" (a .cfl
  /// log read up to damage, which its messages locate), "error" (see error), "interrupted" (stopped,
  /// or never started, because BatchRunOptions::stop was set: its output removed).
  [[nodiscard]] std::string status() const;
};

struct BatchSummary {
  std::vector<BatchLogResult> logs;  ///< in the order given
  std::size_t records = 0, rejected = 0, sensor_frames = 0, frames = 0, failures = 0, errors = 0;
  std::size_t damaged = 0;  ///< .cfl logs read only up to damage (status "damaged")
  std::size_t interrupted = 0;  ///< logs stopped or not started (status "interrupted")
  std::size_t resumed = 0;  ///< logs carried over from an earlier run (BatchLogResult::resumed)
  std::string fingerprint;  ///< BatchRunOptions::fingerprint
  /// Why the journal stopped being written, if it did (the logs after it are not resumable; the batch
  /// and its outputs are unaffected).
  std::string journal_error;
  double seconds = 0;
};

/// What an earlier run of a batch left in its output folder (its summary and its journal), for
/// BatchRunOptions::resume.
struct BatchProgress {
  std::string fingerprint;  ///< the settings the entries were made with (empty when nothing was found)
  std::string source;  ///< the file the fingerprint was read from
  std::vector<BatchLogResult> entries;  ///< the summary's, then the journal's: a later entry of a log wins
  /// Lines or entries that could not be used, each as "FILE:LINE: why" (their logs simply run again).
  std::vector<std::string> notes;
};

/// Reads the summary and the journal an earlier run left (either or both may be missing). A journal
/// whose last line was cut by a kill, or any entry that does not parse, is a note, not an error: its
/// log runs again. Throws InputError when a file exists but cannot be read, or when the two files
/// name different settings.
[[nodiscard]] BatchProgress read_batch_progress(const std::string& summary_path, const std::string& journal_path);

/// A fingerprint of settings given as text: 16 hex digits of its XXH3-64.
[[nodiscard]] std::string settings_fingerprint(const std::string& settings);

/// The journal beside a summary file: "DIR/summary.json" → "DIR/summary.journal" (not *.jsonl, so a
/// folder of logs that holds the output folder's files does not take it for a log).
[[nodiscard]] std::string batch_journal_path(const std::string& summary_path);

struct BatchRunOptions {
  std::string out_dir;  ///< created if missing
  int threads = 0;  ///< logs in parallel: 0 = all cores
  GenerateStreamOptions stream;  ///< base_dir is set per log (its folder)
  /// After each log run (not after those carried over): logs done (carried over ones included), total,
  /// sensor frames run so far (carried over ones not).
  std::function<void(std::size_t, std::size_t, std::size_t)> progress;
  /// Each log's messages (one per line, "LOG:LINE: reason"), when it finishes.
  std::function<void(const BatchLogResult&, const std::string& messages)> report;
  /// When set (by a SIGINT or SIGTERM handler, say): logs not started are not run, running logs stop
  /// at their next record and their partial output is removed; finished outputs stay. All of them
  /// are "interrupted" in the summary.
  const std::atomic<bool>* stop = nullptr;
  /// Appended with each finished log's summary entry and receipt (one JSON line, flushed to disk),
  /// so that a killed batch can be resumed; empty: no journal. Without `resume` it is started anew.
  std::string journal;
  /// The summary file the caller writes at the end: without `resume`, an earlier one of that name is
  /// removed once the config and the output folder are checked (empty: none).
  std::string summary;
  LogShard shard;  ///< the share of the list these logs are, recorded in the journal
  /// What the settings that shape a log's frames hash to (the CLI's: the version, the config, the
  /// robot's files, the options); kept in the journal and the summary.
  std::string fingerprint;
  /// An earlier run's entries (read_batch_progress): a log whose entry verifies (a final status with
  /// output, the log's size and modification time unchanged, the frames file's size and hash as
  /// recorded) is carried over instead of run, and partial files a killed run left for these logs'
  /// outputs are removed. Throws InputError when it was read from files (its source is not empty) with
  /// another fingerprint than `fingerprint`.
  const BatchProgress* resume = nullptr;
};

/// Runs every log. Throws InputError for a bad config (as GeneratorSet does), OutputError when the
/// output folder cannot be created; everything about a single log is in its result.
[[nodiscard]] BatchSummary run_logs(const std::vector<std::string>& logs, const RobotDescription& model,
                                    const RunConfig& config, const BatchRunOptions& options);

/// The summary as one JSON object (docs/batch.md, "Summary files"), with the shard it ran.
[[nodiscard]] std::string batch_summary_json(const BatchSummary& summary, LogShard shard);

}  // namespace contactfuse
