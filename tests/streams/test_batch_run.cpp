// Batch runs (include/contactfuse/streams/batch_run.hpp): listing, sharding, and that each log's frames
// are what a single run writes, for any thread count, with bad logs reported and the others kept.
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "contactfuse/streams/batch_run.hpp"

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

}  // namespace
}  // namespace contactfuse
