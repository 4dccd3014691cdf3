// Batch runs (include/contactfuse/streams/batch_run.hpp): listing, sharding, and that each log's frames
// are what a single run writes, for any thread count, with bad logs reported and the others kept.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "contactfuse/streams/batch_run.hpp"
#include "contactfuse/streams/log_input.hpp"
#include "streams/batch_entry.hpp"

namespace contactfuse {
namespace {
namespace fs = std::filesystem;

const std::string kData = CONTACTFUSE_DATA_DIR;

const RobotDescription& models() {
  static const RobotDescription m = load_robot_description(kData + "/robot");
  return m;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh folder under the test's temporary directory.
fs::path fresh(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("contactfuse_batch_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

/// What `contactfuse run LOG` writes for the log, through the same stream function.
std::string single_run(const std::string& log) {
  RunConfig config;
  config.generators.threads = config.integrator.threads = 1;
  GeneratorSet generators(models().robot, models().sensors, config.generators);
  Integrator integrator(config.integrator);
  std::ifstream in(log);
  std::ostringstream out, err;
  GenerateStreamOptions options;
  options.base_dir = fs::path(log).parent_path().string();
  options.detach_after_s = config.integrator.timeout_s;
  (void)generate_stream(in, log, out, err, models().sensors, generators, &integrator, options);
  return out.str();
}

TEST(BatchRun, ShardsDealTheSortedLogsRoundRobinAndCoverEachOnce) {
  std::vector<std::string> logs;
  for (int i = 0; i < 10; ++i) logs.push_back("log_" + std::to_string(i) + ".jsonl");
  std::multiset<std::string> seen;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::vector<std::string> part = shard_logs(logs, {i, 3});
    EXPECT_EQ(part.size(), i == 0 ? 4u : 3u);
    EXPECT_EQ(part.front(), logs[i]);
    seen.insert(part.begin(), part.end());
  }
  EXPECT_EQ(seen, std::multiset<std::string>(logs.begin(), logs.end()));
  EXPECT_EQ(shard_logs(logs, {0, 1}), logs);
  EXPECT_TRUE(shard_logs(logs, {12, 20}).empty()) << "more shards than logs: some shards are empty";
  EXPECT_THROW((void)shard_logs(logs, {3, 3}), InputError);
  EXPECT_EQ(parse_shard("2/5").index, 2u);
  EXPECT_EQ(parse_shard("2/5").count, 5u);
  for (const char* bad : {"5/5", "1", "-1/3", "a/3", "1/0", "1/3x", "/3", ""})
    EXPECT_THROW((void)parse_shard(bad), InputError) << bad;
}

TEST(BatchRun, ListsAFoldersLogsSortedAndRefusesCollidingNames) {
  const fs::path dir = fresh("list");
  for (const char* name : {"b.jsonl", "a.jsonl", "a.frames.jsonl", "notes.txt", "a.truth.json"})
    std::ofstream(dir / name) << "\n";
  fs::create_directories(dir / "sub.jsonl");  // a folder named like a log is not one
  const std::vector<std::string> logs = list_logs({dir.string(), (dir / "a.jsonl").string()});
  ASSERT_EQ(logs.size(), 2u) << "the folder's two logs, the duplicate once";
  EXPECT_EQ(fs::path(logs[0]).filename(), "a.jsonl");
  EXPECT_EQ(fs::path(logs[1]).filename(), "b.jsonl");
  EXPECT_EQ(frames_file_name("x/y/touch_03.jsonl"), "touch_03.frames.jsonl");
  EXPECT_EQ(frames_file_name("log.txt"), "log.txt.frames.jsonl");
  fs::create_directories(dir / "other");
  std::ofstream(dir / "other" / "a.jsonl") << "\n";
  EXPECT_THROW((void)list_logs({dir.string(), (dir / "other").string()}), InputError) << "two a.frames.jsonl";
  EXPECT_THROW((void)list_logs({(dir / "missing.jsonl").string()}), InputError);
  EXPECT_THROW((void)list_logs({fresh("empty").string()}), InputError) << "a folder without logs";
}

TEST(BatchRun, EachLogsFramesAreASingleRunsForOneAndTwoThreadsAndABadLogIsReported) {
  const fs::path logs_dir = fresh("logs");
  for (const char* name : {"finger_touch", "force_touch", "tactile_touch"})
    fs::copy_file(kData + "/logs/" + name + ".jsonl", logs_dir / (std::string(name) + ".jsonl"));
  std::ofstream(logs_dir / "broken.jsonl")
      << "{\"t\": 0, \"type\": \"hand\", \"commanded\": false, \"actuated\": false}\nnot json\n";
  std::vector<std::string> logs = list_logs({logs_dir.string()});
  ASSERT_EQ(logs.size(), 4u);
  logs.push_back((logs_dir / "removed_since.jsonl").string());  // listed, then gone: this log only fails

  std::string outputs[2];
  for (const int threads : {1, 2}) {
    const fs::path out = fresh("out" + std::to_string(threads));
    BatchRunOptions options;
    options.out_dir = (out / "new" / "folder").string();  // created
    options.threads = threads;
    std::size_t reports = 0, last_done = 0;
    std::string messages_seen;
    options.report = [&](const BatchLogResult&, const std::string& m) { ++reports, messages_seen += m; };
    options.progress = [&](std::size_t done, std::size_t total, std::size_t) {
      EXPECT_EQ(total, 5u);
      EXPECT_GT(done, last_done);
      last_done = done;
    };
    const BatchSummary s = run_logs(logs, models(), RunConfig{}, options);
    ASSERT_EQ(s.logs.size(), 5u);
    EXPECT_EQ(reports, 5u);
    EXPECT_EQ(last_done, 5u);
    for (const BatchLogResult& r : s.logs) {
      const std::string name = fs::path(r.log).filename().string();
      if (name == "removed_since.jsonl") {
        EXPECT_EQ(r.status(), "error");
        EXPECT_NE(r.error.find("cannot open"), std::string::npos) << r.error;
        EXPECT_TRUE(r.output.empty());
        EXPECT_FALSE(fs::exists(fs::path(options.out_dir) / "removed_since.frames.jsonl"));
      } else if (name == "broken.jsonl") {
        EXPECT_EQ(r.status(), "rejected");
        EXPECT_EQ(r.stats.rejected, 1u);
        EXPECT_NE(messages_seen.find(r.log + ":2:"), std::string::npos)
            << "LOG:LINE of the bad record: " << messages_seen;
      } else {
        EXPECT_EQ(r.status(), "ok") << name;
        ASSERT_FALSE(r.output.empty());
        EXPECT_GT(r.stats.frames, 0u);
        EXPECT_EQ(read_file(r.output), single_run(r.log)) << name << ": the batch writes what run LOG writes";
      }
    }
    EXPECT_EQ(s.errors, 1u);
    EXPECT_EQ(s.rejected, 1u);
    for (const auto& e : fs::directory_iterator(options.out_dir))
      EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << "no temporary file stays: " << e.path();
    const nlohmann::json j = nlohmann::json::parse(batch_summary_json(s, {1, 4}));
    EXPECT_EQ(j.at("shard"), nlohmann::json::array({1, 4}));
    EXPECT_EQ(j.at("logs").size(), 5u);
    EXPECT_EQ(j.at("totals").at("errors"), 1);
    EXPECT_EQ(j.at("totals").at("frames"), s.frames);
    outputs[threads - 1] = batch_summary_json(s, {0, 1});
    for (const BatchLogResult& r : s.logs)
      if (!r.output.empty()) outputs[threads - 1] += read_file(r.output);
  }
  EXPECT_EQ(outputs[0], outputs[1]) << "summary and frames identical for 1 and 2 threads";
}

/// The three shipped logs that need no mesh, copied to a fresh folder.
std::vector<std::string> three_logs(const std::string& name) {
  const fs::path dir = fresh(name);
  for (const char* log : {"finger_touch", "force_touch", "tactile_touch"})
    fs::copy_file(kData + "/logs/" + log + ".jsonl", dir / (std::string(log) + ".jsonl"));
  return list_logs({dir.string()});
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(BatchRun, AKilledBatchResumesFromItsJournalAndRunsOnlyWhatDidNotFinish) {
  const std::vector<std::string> logs = three_logs("resume_logs");
  const fs::path out = fresh("resume_out");
  BatchRunOptions options;
  options.out_dir = out.string();
  options.journal = (out / "summary.journal").string();
  options.fingerprint = settings_fingerprint("the settings");
  const BatchSummary whole = run_logs(logs, models(), RunConfig{}, options);
  ASSERT_EQ(whole.errors, 0u);
  std::vector<std::string> journal = lines_of(read_file(options.journal));
  ASSERT_EQ(journal.size(), 4u) << "a header and one line per log";
  EXPECT_EQ(batch::parse_journal_header(journal[0]), options.fingerprint);

  // What kill -9 leaves: the header, the first log to finish, the second one's line cut short, and
  // the third log's frames file written but its line not yet (it must run again: nothing vouches for it).
  std::string why;
  const auto first = batch::parse_entry(journal[1], out.string(), why);
  ASSERT_TRUE(first) << why;
  std::ofstream(options.journal, std::ios::trunc) << journal[0] << '\n'
                                                  << journal[1] << '\n'
                                                  << journal[2].substr(0, journal[2].size() / 2);
  const BatchProgress earlier = read_batch_progress((out / "summary.json").string(), options.journal);
  EXPECT_EQ(earlier.fingerprint, options.fingerprint);
  ASSERT_EQ(earlier.entries.size(), 1u);
  EXPECT_EQ(earlier.entries[0].log, first->log);
  ASSERT_EQ(earlier.notes.size(), 1u);
  EXPECT_NE(earlier.notes[0].find("summary.journal:3: cut short"), std::string::npos) << earlier.notes[0];
  std::ofstream(out / (fs::path(first->output).filename().string() + ".partial-999999")) << "half";

  for (const int threads : {1, 2}) {
    BatchRunOptions again = options;
    again.threads = threads;
    again.resume = &earlier;
    std::size_t progress_calls = 0;
    again.progress = [&](std::size_t, std::size_t, std::size_t) { ++progress_calls; };
    const BatchSummary resumed = run_logs(logs, models(), RunConfig{}, again);
    EXPECT_EQ(resumed.resumed, 1u);
    EXPECT_EQ(progress_calls, 2u) << "progress after each log run, not after the one carried over";
    for (const BatchLogResult& r : resumed.logs) EXPECT_EQ(r.resumed, r.log == first->log) << r.log;
    EXPECT_EQ(batch_summary_json(resumed, {0, 1}), batch_summary_json(whole, {0, 1}))
        << "each log once, with what the uninterrupted batch recorded (" << threads << " threads)";
    for (const BatchLogResult& r : whole.logs) EXPECT_EQ(read_file(r.output), single_run(r.log));
    for (const auto& e : fs::directory_iterator(out))
      EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << "a killed run's partial stays: " << e.path();
    // The resumed run appended to the journal after terminating the cut line: every log is in it.
    const BatchProgress after = read_batch_progress((out / "summary.json").string(), options.journal);
    std::set<std::string> journaled;
    for (const BatchLogResult& e : after.entries) journaled.insert(e.log);
    EXPECT_EQ(journaled, std::set<std::string>(logs.begin(), logs.end()));
  }
}

TEST(BatchRun, AResumeDistrustsChangedFilesAndRefusesOtherSettings) {
  const std::vector<std::string> logs = three_logs("distrust_logs");
  const fs::path out = fresh("distrust_out");
  BatchRunOptions options;
  options.out_dir = out.string();
  options.fingerprint = settings_fingerprint("a");
  const BatchSummary whole = run_logs(logs, models(), RunConfig{}, options);
  {
    std::ofstream summary(out / "summary.json");
    summary << batch_summary_json(whole, {0, 1});
  }
  const BatchProgress earlier = read_batch_progress((out / "summary.json").string(), (out / "none.journal").string());
  ASSERT_EQ(earlier.entries.size(), 3u);
  EXPECT_TRUE(earlier.notes.empty());

  // The same size, one byte different: only the hash tells.
  std::string changed = read_file(whole.logs[0].output);
  changed[changed.size() / 2] = changed[changed.size() / 2] == 'x' ? 'y' : 'x';
  std::ofstream(whole.logs[0].output, std::ios::binary | std::ios::trunc) << changed;
  EXPECT_NE(batch::verify_entry(earlier.entries[0]).value_or("").find("changed since it was written"),
            std::string::npos);
  const auto log_time = fs::last_write_time(logs[1]);
  fs::last_write_time(logs[1], log_time - std::chrono::hours(1));
  EXPECT_NE(batch::verify_entry(earlier.entries[1]).value_or("").find("the log changed since"), std::string::npos);
  EXPECT_EQ(batch::verify_entry(earlier.entries[2]), std::nullopt);

  BatchRunOptions again = options;
  again.resume = &earlier;
  std::string messages;
  again.report = [&](const BatchLogResult&, const std::string& m) { messages += m; };
  const BatchSummary resumed = run_logs(logs, models(), RunConfig{}, again);
  EXPECT_EQ(resumed.resumed, 1u);
  EXPECT_NE(messages.find(logs[0] + ": its earlier output is not kept"), std::string::npos) << messages;
  EXPECT_NE(messages.find(logs[1] + ": its earlier output is not kept"), std::string::npos) << messages;
  EXPECT_EQ(read_file(whole.logs[0].output), single_run(logs[0])) << "the changed frames file is rebuilt";
  EXPECT_NE(resumed.logs[1].receipt.log_mtime_ns, whole.logs[1].receipt.log_mtime_ns) << "the log's new time";

  again.fingerprint = settings_fingerprint("b");
  try {
    (void)run_logs(logs, models(), RunConfig{}, again);
    ADD_FAILURE() << "a resume with other settings ran";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("was written with other settings"), std::string::npos) << e.what();
  }
}

TEST(LogInput, SaysWhenTheFileItReadsChangedGrewOrWasReplaced) {
  const fs::path dir = fresh("changing");
  const fs::path log = dir / "log.jsonl";
  std::ofstream(log) << "{\"t\": 0, \"type\": \"hand\", \"commanded\": false, \"actuated\": false}\n";
  {
    const LogInput in = LogInput::open(log.string());
    EXPECT_EQ(in.changed_while_read(), std::nullopt);
    std::ofstream(log, std::ios::app) << "\n";
    const std::string why = in.changed_while_read().value_or("");
    EXPECT_NE(why.find("changed while it was read (64 bytes when opened, 65 at the end)"), std::string::npos) << why;
  }
  {
    const LogInput in = LogInput::open(log.string());
    fs::rename(log, dir / "moved.jsonl");
    EXPECT_NE(in.changed_while_read().value_or("").find("was removed or renamed"), std::string::npos);
    std::ofstream(log) << "\n";
    EXPECT_NE(in.changed_while_read().value_or("").find("was replaced by another file"), std::string::npos);
  }
}

TEST(BatchRun, SummaryEntriesReadBackAsWrittenAndABadOneIsNamed) {
  BatchLogResult r;
  r.log = "logs/a b\"c.jsonl";
  r.output = "/out/a b\"c.frames.jsonl";
  r.stats.records = 12, r.stats.rejected = 2, r.stats.sensor_frames = 5, r.stats.frames = 4, r.stats.failures = 1;
  r.receipt = {.log_bytes = 100, .log_mtime_ns = -5, .frames_bytes = 300, .frames_xxh3 = 0xfedcba9876543210u};
  for (const bool damaged : {false, true}) {
    r.stats.damaged = damaged;
    std::string why;
    const auto back = batch::parse_entry(batch::entry_json(r), "/out", why);
    ASSERT_TRUE(back) << why;
    EXPECT_EQ(back->log, r.log);
    EXPECT_EQ(back->output, r.output);
    EXPECT_EQ(back->status(), damaged ? "damaged" : "failed");
    EXPECT_EQ(back->receipt, r.receipt);
    EXPECT_EQ(batch::entry_json(*back), batch::entry_json(r));
  }
  BatchLogResult stopped;
  stopped.log = "x.jsonl";
  stopped.interrupted = true;
  std::string why;
  const auto back = batch::parse_entry(batch::entry_json(stopped), "/out", why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(back->status(), "interrupted");
  EXPECT_NE(batch::verify_entry(*back).value_or("").find("without output"), std::string::npos);

  const std::string good = batch::entry_json(r);
  const auto refused = [&](const std::string& text, const std::string& reason) {
    std::string because;
    EXPECT_FALSE(batch::parse_entry(text, "/out", because)) << text;
    EXPECT_NE(because.find(reason), std::string::npos) << because;
  };
  refused("[1]", "not a JSON object");
  nlohmann::json j = nlohmann::json::parse(good);
  j.erase("frames");
  refused(j.dump(), "\"frames\"");
  j = nlohmann::json::parse(good);
  j["records"] = -1;
  refused(j.dump(), "no count field \"records\"");
  j = nlohmann::json::parse(good);
  j["status"] = "ok";
  refused(j.dump(), "is not what its counts give");
  j = nlohmann::json::parse(good);
  j["output"] = "../elsewhere.frames.jsonl";
  refused(j.dump(), "not a file name in the output folder");
  j = nlohmann::json::parse(good);
  j["frames_xxh3"] = "12";
  refused(j.dump(), "not 16 hex digits");
}

}  // namespace
}  // namespace contactfuse
