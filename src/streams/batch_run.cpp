#include "contactfuse/streams/batch_run.hpp"

#include "contactfuse/streams/log_input.hpp"

#include <algorithm>
#include <chrono>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "contactfuse/core/errors.hpp"
#include "streams/batch_entry.hpp"
#include "util/text_format.hpp"
#include "util/whole_file.hpp"

namespace contactfuse {
namespace fs = std::filesystem;

LogShard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  LogShard s;
  const auto number = [&](std::string_view part, std::size_t& out) {
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), out);
    return ec == std::errc() && end == part.data() + part.size() && !part.empty();
  };
  if (slash == std::string::npos || !number(std::string_view(text).substr(0, slash), s.index) ||
      !number(std::string_view(text).substr(slash + 1), s.count) || s.count == 0 || s.index >= s.count)
    throw InputError("shard '" + text + "': expected I/N with 0 <= I < N (e.g. 0/4 ... 3/4)");
  return s;
}

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

std::string frames_file_name(const std::string& log) {
  std::string name = fs::path(log).filename().string();
  if (ends_with(name, ".jsonl"))
    name.resize(name.size() - 6);
  else if (ends_with(name, ".cfl") || ends_with(name, ".bag"))
    name.resize(name.size() - 4);
  return name + ".frames.jsonl";
}

std::vector<std::string> list_logs(const std::vector<std::string>& inputs) {
  std::vector<std::string> logs;
  for (const std::string& input : inputs) {
    std::error_code error;
    const fs::file_status st = fs::status(input, error);
    if (!fs::exists(st)) throw InputError("log '" + input + "' does not exist");
    if (error) throw InputError("log '" + input + "': " + error.message());
    if (!fs::is_directory(st)) {
      logs.push_back(input);
      continue;
    }
    std::size_t found = 0;
    // Error codes throughout: a folder that cannot be read is a message naming it, not an exception
    // the caller did not expect.
    fs::directory_iterator it(input, error), end;
    for (; !error && it != end; it.increment(error)) {
      const std::string name = it->path().filename().string();
      if ((!ends_with(name, ".jsonl") && !ends_with(name, ".cfl")) || ends_with(name, ".frames.jsonl")) continue;
      std::error_code regular_error;
      if (!it->is_regular_file(regular_error)) continue;
      logs.push_back(it->path().string());
      ++found;
    }
    if (error) throw InputError("cannot list the folder '" + input + "': " + error.message());
    if (found == 0) throw InputError("the folder '" + input + "' holds no *.jsonl or *.cfl log");
  }
  std::sort(logs.begin(), logs.end());
  logs.erase(std::unique(logs.begin(), logs.end()), logs.end());
  std::map<std::string, const std::string*> outputs;
  for (const std::string& log : logs) {
    const auto [it, inserted] = outputs.emplace(frames_file_name(log), &log);
    if (!inserted)
      throw InputError("logs '" + *it->second + "' and '" + log + "' would both write '" + it->first +
                       "': give them different names or run them in separate batches");
  }
  return logs;
}

std::vector<std::string> shard_logs(const std::vector<std::string>& logs, LogShard shard) {
  if (shard.count == 0 || shard.index >= shard.count)
    throw InputError("shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count) +
                     ": expected 0 <= I < N");
  std::vector<std::string> out;
  for (std::size_t k = shard.index; k < logs.size(); k += shard.count) out.push_back(logs[k]);
  return out;
}

std::string BatchLogResult::status() const {
  if (interrupted) return "interrupted";
  if (!error.empty()) return "error";
  if (stats.damaged) return "damaged";  // before failed: the log was not read whole
  if (stats.failures > 0) return "failed";
  if (stats.rejected > 0) return "rejected";
  return "ok";
}

namespace {

/// One log, start to end: its own generators and integrator, frames to a temporary file renamed
/// when complete.
BatchLogResult run_one(const std::string& log, const RobotDescription& model, const RunConfig& config,
                       const BatchRunOptions& options, std::ostringstream& err) {
  const auto start = std::chrono::steady_clock::now();
  BatchLogResult r;
  r.log = log;
  (void)batch::stat_log(log, r.receipt);  // before it is read: a log that grows meanwhile runs again on resume
  {
    // A frames file from an earlier batch must not pass for this one's if this log fails.
    std::error_code ignored;
    fs::remove(fs::path(options.out_dir) / frames_file_name(log), ignored);
  }
  std::optional<LogInput> in;
  try {
    in.emplace(LogInput::open(log, options.stream.max_record_bytes));
  } catch (const InputError& e) {
    r.error = e.what();
  }
  if (r.error.empty()) {
    const fs::path output = fs::path(options.out_dir) / frames_file_name(log);
    WholeFile out;  // removes its partial file unless committed: nothing that looks complete stays behind
    if (const auto why = out.open(output.string())) {
      r.error = *why;
    } else {
      GeneratorSet generators(model.robot, model.sensors, config.generators);
      Integrator integrator(config.integrator);
      GenerateStreamOptions stream = options.stream;
      stream.base_dir = fs::path(log).parent_path().string();
      stream.stop = options.stop;
      try {
        r.stats = generate_log(*in, out.stream(), err, model.sensors, generators, &integrator, stream);
      } catch (const InputError& e) {  // a .cfl hypothesis-cloud log, not a sensor log
        r.error = e.what();
      }
      if (!r.error.empty()) {
      } else if (r.stats.interrupted) {
        r.interrupted = true;
      } else if (r.stats.write_failed || !out.stream()) {
        r.error = "write error on '" + out.partial() + "'" + write_failure_reason(out.partial());
      } else if (in->read_failed()) {
        r.error = "read error after record " + std::to_string(r.stats.records);
      } else if (const auto changed = in->changed_while_read()) {
        r.error = *changed;
      } else if (const auto not_renamed = out.commit()) {
        r.error = *not_renamed;
      } else {
        r.output = output.string();
        if (const auto unhashed = batch::hash_frames(r.output, r.receipt))
          err << log << ": its frames file cannot be hashed for a later --resume (" << *unhashed
              << "): a resumed batch runs it again\n";
      }
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

/// The batch's journal: one line per finished log, appended and flushed to disk as each finishes, so
/// that what a kill leaves is every finished log's line and at most one line cut short.
class Journal {
 public:
  Journal() = default;
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  ~Journal() {
    if (fd_ >= 0) ::close(fd_);
  }

  /// Starts the file anew with `header`, or (append) continues it, after a newline if a kill cut its
  /// last line. Throws OutputError when it cannot.
  void open(const std::string& path, const std::string& header, bool append) {
    path_ = path;
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | (append ? O_APPEND : O_TRUNC),
                 0644);  // read: its last byte
    if (fd_ < 0) throw OutputError("cannot open the batch journal '" + path + "': " + std::strerror(errno));
    struct stat st {};
    std::string start;
    if (::fstat(fd_, &st) == 0 && st.st_size == 0) {
      start = header + "\n";
    } else {
      char last = '\n';
      if (::pread(fd_, &last, 1, st.st_size - 1) == 1 && last != '\n') start = "\n";
    }
    if (!start.empty())
      if (const auto why = add(start)) throw OutputError(*why);
  }

  /// Appends the line; the first failure is kept in `error` and ends the journal (the batch goes on).
  void append(const std::string& line, std::string& error) {
    if (fd_ < 0) return;
    if (const auto why = add(line + "\n")) {
      error = *why;
      ::close(fd_), fd_ = -1;
    }
  }

 private:
  std::optional<std::string> add(const std::string& text) {
    for (std::size_t done = 0; done < text.size();) {
      const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return "cannot write the batch journal '" + path_ + "': " + std::strerror(errno);
      done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd_) != 0 && errno != EINVAL)
      return "cannot flush the batch journal '" + path_ + "' to disk: " + std::string(std::strerror(errno));
    return std::nullopt;
  }

  int fd_ = -1;
  std::string path_;
};

/// Partial files a killed run left for this batch's outputs ("NAME.partial-PID[-K]"): removed when
/// resuming, since no other run writes these outputs then.
void remove_stale_partials(const std::string& out_dir, const std::vector<std::string>& logs) {
  std::set<std::string> outputs;
  for (const std::string& log : logs) outputs.insert(frames_file_name(log));
  std::error_code error;
  std::vector<fs::path> stale;
  for (fs::directory_iterator it(out_dir, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    const auto mark = name.rfind(".partial-");
    if (mark != std::string::npos && outputs.count(name.substr(0, mark))) stale.push_back(it->path());
  }
  for (const fs::path& p : stale) fs::remove(p, error);
}

}  // namespace

BatchSummary run_logs(const std::vector<std::string>& logs, const RobotDescription& model,
                      const RunConfig& input_config, const BatchRunOptions& options) {
  RunConfig config = input_config;
  config.generators.threads = config.integrator.threads = 1;  // the logs are the parallel unit
  config.validate();
  { GeneratorSet probe(model.robot, model.sensors, config.generators); }  // a bad config fails here, once
  std::error_code error;
  fs::create_directories(options.out_dir, error);
  if (error || !fs::is_directory(options.out_dir))
    throw OutputError("cannot create the output folder '" + options.out_dir + "'" +
                      (error ? ": " + error.message() : ""));

  std::map<std::string, const BatchLogResult*> earlier;  // the last entry of each log
  if (options.resume) {
    if (!options.resume->source.empty() && options.resume->fingerprint != options.fingerprint)
      throw InputError("'" + options.resume->source +
                       "' was written with other settings (the config, the robot's files, the options or the "
                       "contactfuse version differ): run without --resume to start over, or use another --out-dir");
    for (const BatchLogResult& e : options.resume->entries) earlier[e.log] = &e;
    remove_stale_partials(options.out_dir, logs);
  }
  Journal journal;
  if (!options.journal.empty())
    journal.open(options.journal, batch::journal_header(options.fingerprint, options.shard), options.resume != nullptr);
  if (!options.resume && !options.summary.empty()) {
    // A batch started anew, its config and folder checked: an earlier summary must not pass for this
    // one's if it is killed.
    std::error_code ignored;
    fs::remove(options.summary, ignored);
  }

  const auto start = std::chrono::steady_clock::now();
  BatchSummary summary;
  summary.fingerprint = options.fingerprint;
  summary.logs.resize(logs.size());
  std::size_t done = 0, frames_done = 0;  // under `call`
  std::mutex call;
  tbb::task_arena arena(options.threads == 0 ? tbb::task_arena::automatic : options.threads);
  arena.execute([&] {
    // Grain 1: a log is seconds of work, and logs differ in length.
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, logs.size(), 1), [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t i = range.begin(); i != range.end(); ++i) {
            std::ostringstream messages;
            bool carried = false;
            try {
              if (const auto e = earlier.find(logs[i]); e != earlier.end()) {
                if (const auto why = batch::verify_entry(*e->second)) {
                  messages << logs[i] << ": its earlier output is not kept (" << *why << "): it runs again\n";
                } else {
                  summary.logs[i] = *e->second;
                  summary.logs[i].resumed = carried = true;
                }
              }
              if (carried) {
              } else if (options.stop && options.stop->load()) {  // not started: nothing of it is written
                summary.logs[i].log = logs[i];
                summary.logs[i].interrupted = true;
              } else {
                summary.logs[i] = run_one(logs[i], model, config, options, messages);
              }
            } catch (const std::exception& e) {  // SceneError of a mesh, bad_alloc: this log only
              summary.logs[i].log = logs[i];
              summary.logs[i].error = e.what();  // run_one's WholeFile removed its partial file
            }
            // Counted under the lock too, so that progress() sees 1, 2, 3, ... in order.
            const std::lock_guard<std::mutex> lock(call);
            // A carried entry is in the summary or the journal already.
            if (!carried && !summary.logs[i].interrupted) {
              try {
                journal.append(batch::entry_json(summary.logs[i]), summary.journal_error);
              } catch (const std::exception& e) {  // bad_alloc: this entry is not resumable, the batch goes on
                if (summary.journal_error.empty()) summary.journal_error = e.what();
              }
            }
            done += 1, frames_done += carried ? 0 : summary.logs[i].stats.sensor_frames;
            if (options.report) options.report(summary.logs[i], messages.str());
            if (options.progress && !carried) options.progress(done, logs.size(), frames_done);
          }
        });
  });
  for (const BatchLogResult& r : summary.logs) {
    summary.records += r.stats.records, summary.rejected += r.stats.rejected;
    summary.damaged += r.stats.damaged ? 1 : 0;
    summary.sensor_frames += r.stats.sensor_frames, summary.frames += r.stats.frames;
    summary.failures += r.stats.failures, summary.errors += !r.error.empty() && !r.interrupted;
    summary.interrupted += r.interrupted ? 1 : 0;
    summary.resumed += r.resumed ? 1 : 0;
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

std::string batch_summary_json(const BatchSummary& s, LogShard shard) {
  std::string out = "{\"shard\": [" + std::to_string(shard.index) + ", " + std::to_string(shard.count) +
                    "], \"fingerprint\": " + json_quoted(s.fingerprint) + ", \"logs\": [";
  for (std::size_t i = 0; i < s.logs.size(); ++i) out += (i ? ", " : "") + batch::entry_json(s.logs[i]);
  out += "], \"totals\": {\"logs\": " + std::to_string(s.logs.size()) + ", \"records\": " + std::to_string(s.records) +
         ", \"rejected\": " + std::to_string(s.rejected) + ", \"sensor_frames\": " + std::to_string(s.sensor_frames) +
         ", \"frames\": " + std::to_string(s.frames) + ", \"failures\": " + std::to_string(s.failures) +
         ", \"errors\": " + std::to_string(s.errors) + ", \"interrupted\": " + std::to_string(s.interrupted) + "}}\n";
  return out;
}

}  // namespace contactfuse
