// `contactfuse generate` and `contactfuse run`: their options and help (the work is in generate_stream).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "cli/cli.hpp"
#include "contactfuse/ros/bag_topics.hpp"
#include "contactfuse/ros/ros_bag_output.hpp"
#include "contactfuse/io/run_config.hpp"
#include "contactfuse/streams/batch_run.hpp"
#include "contactfuse/streams/generate_stream.hpp"
#include "util/text_format.hpp"

namespace contactfuse::cli {
namespace {

constexpr const char* kFooter =
    R"(generate writes clouds of contact hypotheses, one per generator and sensor frame, in the input
format of `contactfuse fuse`. run generates and fuses in one process and writes frames of contacts,
exactly what `generate LOG | fuse -` gives with the same integrator settings.

Sensor log records, one JSON object a line, in time order; records with the same t form a frame:
  {"t": 0.1, "type": "joints", "positions": {"arm_joint_1": 0.3, ...}}        rad or m
  {"t": 0.1, "type": "hand", "commanded": false, "actuated": false}          the fingers' flags
  {"t": 0.1, "type": "wrench", "wrench": [fx, fy, fz, tx, ty, tz]}            on the hand, N and N m,
                                                                            force-torque sensor frame
  {"t": 0.1, "type": "tactile", "pad": "finger_1_tip", "rows": 8, "cols": 3, "values": [...]}
  {"t": 0.1, "type": "points", "frame": "camera", "points": [[x, y, z], ...]}  or "pcd": "FILE.pcd";
                                                                            frame camera (default) or root
  {"t": 0.1, "type": "object_pose", "mesh": "objects/box.obj", "position": [x, y, z],
   "orientation": [qx, qy, qz, qw]}                                         perceived object, root frame
  {"t": 0, "type": "scene", "table_height_m": 0.0, "boxes": [{"min": [x, y, z], "max": [x, y, z]}]}
                                                                            the config's scene, carried by the
                                                                            log (before the first points)
Relative paths are relative to the log's folder. Joint values and hand flags persist.
A ROS 1 bag is read through a topic map (--topics, default DIR/topics.yml of --robot): JointState,
WrenchStamped, PointCloud2, PoseStamped, Float32MultiArray (tactile) and Bool (hand) messages become
these records, t from their header stamps; messages are numbered in bag order (docs/ros.md).

Generators (run when their input is in a frame, unless the config disables them):
  tactile (regular)       taxels above a noise floor, value / max (Eq. 4.6)
  force_torque (regular)  line of action of the wrench on the hand's sphere model, 1/n (Eq. 4.8-4.9)
  range (regular)         occupancy grid from the first object cloud; on object motion (ICP),
                          likely occupied voxels touching the robot, 1/n (Eq. 4.10-4.11)
  finger_pose (regular)   a compliant joint pushed off its reference while the hand is neither
                          commanded nor actuated: the finger's surface, 1/n
  motion (support, 0.3)   the surface of the robot at q + (q - q_prev) (Eq. 4.12-4.13)
  simulator (support, 0.5) the robot's surface touching the object mesh at its perceived pose
  null (null)             the config's boxes, and with swept: true the space the robot swept
Every generator that runs writes a cloud, empty when it finds nothing (none when it fails). Before a
generator's first cloud a {"sources": [...]} record declares it, so a sensor frame's clouds complete
one frame together; a generator silent for longer than integrator.timeout_s is detached
({"t", "source", "detach": true}), so frames do not wait for a sensor that went quiet.

A bad record (malformed JSON, unknown or missing field, unknown pad, wrong taxel count, negative
taxel, non-unit quaternion, unreadable PCD, time going backwards, a second wrench, points or
object_pose record or a second reading of one pad at one time) is
reported on standard error as LOG:LINE: reason (LOG: chunk N (byte O): reason in a .cfl log, LOG:
message N on TOPIC: reason in a bag) and skipped; a damaged .cfl log is read up to the damage, reported as LOG: byte O, chunk N: why. A generator that cannot use its input
is reported as LOG:LINE: GENERATOR generator: reason. A summary goes to standard error.
Exit status: 0 all accepted, 1 some rejected or failed, 2 usage, model or I/O error, 3 internal error.
Batch (run --out-dir DIR LOG_OR_FOLDER...): each log is an independent task, --threads of them at once;
DIR/<name>.frames.jsonl per log (what run LOG writes, byte for byte), DIR/summary.json; --shard I/N
runs share I of N of the sorted logs (DIR/shard-I-of-N.json); scripts/slurm/ submits a job array and
merges the shards. Exit 2 also when some log could not be read or written (the others still run).
SIGINT or SIGTERM stops a batch: finished outputs stay, the unfinished are removed, summary.json
says which ("interrupted"), exit 130. Each finished log is also appended to DIR/summary.journal as it
finishes, so that run --resume, after a signal or a kill -9, runs only the logs not finished since.
Formats: docs/sensor_log.md, docs/formats.md, docs/batch.md; generators: docs/generators.md.)";

struct GenerateArgs {
  std::string input, output = "-", robot_dir;
  std::vector<std::string> inputs;  // run: one log, or with --out-dir any number of logs and folders
  std::optional<std::string> out_dir, shard;
  std::optional<std::string> config_path;
  std::optional<std::string> output_format;  // generate: jsonl or cfl
  std::optional<std::string> topics_path;  // a ROS bag's topic map (default: ROBOT/topics.yml)
  std::optional<std::string> bag_out;  // run: frames also as a ROS bag
  bool strict_robot = false;
  bool resume = false;  // run --out-dir: carry over the logs an earlier run of the batch finished
  std::optional<int> threads;
  FrameOutputOptions frame_output;
  GenerateStreamOptions stream;
};

int run_batch(GenerateArgs& args, const RunConfig& config, const RobotDescription& model);

/// A ROS bag's topic map into args.stream.bag_topics: --topics, else DIR/topics.yml of --robot.
/// `bag` names the bag that needs it. Returns the file read, or the usage error's status in `status`.
std::string load_topics(const char* verb, GenerateArgs& args, const std::string& bag, int& status) {
  namespace fs = std::filesystem;
  status = 0;
  if (!ros_bags_supported()) {
    status = usage_error(
        verb, "input '" + bag +
                  "' is a ROS bag, and this contactfuse was built without ROS bag support "
                  "(librosbag-dev was not found, or CONTACTFUSE_WITH_ROS=OFF; scripts/setup.sh installs it)");
    return "";
  }
  std::string file = args.topics_path.value_or((fs::path(args.robot_dir) / "topics.yml").string());
  std::error_code error;
  if (!args.topics_path && !fs::exists(file, error)) {
    status = usage_error(verb, "input '" + bag +
                                   "' is a ROS bag: give --topics FILE, the map of its topics to the sensors (" + file +
                                   " does not exist; docs/ros.md)");
    return "";
  }
  try {
    args.stream.bag_topics = load_bag_topic_map(file);
  } catch (const ConfigError& e) {
    status = usage_error(verb, e.what());
  }
  return file;
}

/// The option combinations `run` refuses (usage errors), before anything is read; nullopt when they hold.
std::optional<int> refuse_run_options(const char* verb, GenerateArgs& args) {
  if (args.shard && !args.out_dir) return usage_error(verb, "--shard needs --out-dir");
  if (args.resume && !args.out_dir) return usage_error(verb, "--resume needs --out-dir");
  if (!args.out_dir && args.inputs.size() > 1) return usage_error(verb, "several logs need --out-dir DIR");
  if (args.out_dir && args.output != "-") return usage_error(verb, "-o and --out-dir exclude each other");
  if (args.out_dir && args.frame_output.save_space)
    return usage_error(verb, "--save-space takes one log, not --out-dir");
  if (args.out_dir && std::find(args.inputs.begin(), args.inputs.end(), "-") != args.inputs.end())
    return usage_error(verb, "--out-dir reads files, not standard input (-)");
  if (!args.out_dir) args.input = args.inputs.front();
  return std::nullopt;
}

/// The run config (with the options that override it, validated) and the robot description.
std::optional<int> load_config_and_robot(const char* verb, GenerateArgs& args, RunConfig& config,
                                         std::optional<RobotDescription>& model) {
  try {
    if (args.config_path) config = load_run_config(*args.config_path);
    if (args.threads) config.generators.threads = config.integrator.threads = *args.threads;
    args.frame_output.apply(config.integrator.tracking);
    try {
      config.validate();  // every range, before anything is built from it
    } catch (const InputError& e) {
      if (!args.config_path) throw;
      throw ConfigError("config '" + *args.config_path + "' (or an option): " + e.what());
    }
    model = load_robot_description(args.robot_dir, {.strict_links = args.strict_robot});
  } catch (const std::runtime_error& e) {  // ModelError, InputError: a file or value that cannot be used
    return usage_error(verb, e.what());
  }
  for (const std::string& w : model->spheres.warnings)
    std::cerr << "contactfuse " << verb << ": warning: " << w << '\n';
  return std::nullopt;
}

/// The sensor log, opened in its format (JSON Lines, .cfl or a ROS bag with its topic map, whose file
/// goes to `topics_file`).
std::optional<int> open_log(const char* verb, bool run, GenerateArgs& args, std::optional<LogInput>& log,
                            std::string& topics_file) {
  namespace fs = std::filesystem;
  GenerateStreamOptions& options = args.stream;
  if (args.input != "-") {
    std::error_code error;
    if (fs::is_directory(args.input, error))
      return usage_error(verb, "input '" + args.input + "' is a directory" +
                                   (run ? std::string(": give --out-dir DIR to run every *.jsonl and *.cfl log in it")
                                        : std::string()));
    options.base_dir = fs::path(args.input).parent_path().string();
  }
  try {
    log.emplace(LogInput::open(args.input, options.max_record_bytes));
  } catch (const InputError& e) {
    return usage_error(verb, e.what());
  }
  if (log->format() == LogFormat::kRosBag) {
    int status = 0;
    topics_file = load_topics(verb, args, args.input, status);
    if (status) return status;
  } else if (args.topics_path) {
    std::cerr << "contactfuse " << verb << ": warning: --topics is for ROS bags; '" << args.input
              << "' is not one, so it is not read\n";
  }
  return std::nullopt;
}

/// --bag-out: the same frames as a ROS bag, written aside and renamed when complete, like -o; each
/// frame reaches it through options.on_frame.
std::optional<int> open_bag_output(const char* verb, GenerateArgs& args, const RobotModel& robot,
                                   std::vector<ReadFile>& reads, OutputFile& bag_file,
                                   std::optional<RosBagFrameWriter>& bag) {
  namespace fs = std::filesystem;
  // The frames file is not there yet (or is standard output): compared by name and by what
  // standard output is.
  std::error_code e1, e2;
  if (*args.bag_out == "-" ||
      (args.output != "-" && fs::weakly_canonical(*args.bag_out, e1) == fs::weakly_canonical(args.output, e2)))
    return usage_error(verb,
                       "--bag-out '" + *args.bag_out + "' is where -o writes the frames: give the bag another name");
  if (args.output == "-") reads.push_back({"standard output", "/dev/stdout"});
  if (const auto error = open_output(*args.bag_out, reads, bag_file)) return usage_error(verb, *error);
  bag_file.stream().close();  // rosbag writes it by name
  std::string root;
  for (const RobotLink& link : robot.links())
    if (link.parent_joint < 0) root = link.name;
  try {
    bag.emplace(bag_file.partial(), root, *args.bag_out);
  } catch (const OutputError& e) {
    return usage_error(verb, e.what());
  }
  args.stream.on_frame = [&bag](const Frame& frame, const Integrator& fused) { bag->write(frame, fused.space()); };
  return std::nullopt;
}

/// After the log: what failed on the way (exit status 2), else the outputs put in place, the bag
/// first (a bag that cannot be finished leaves neither output in place).
std::optional<int> finish_outputs(const char* verb, const GenerateArgs& args, const GenerateStats& stats,
                                  const LogInput& log, const std::ostream& out, OutputFile& out_file,
                                  std::optional<RosBagFrameWriter>& bag, OutputFile& bag_file) {
  if (stats.sink_failed) {  // --bag-out: reported where it happened, with the bag's name
    std::cerr << "contactfuse " << verb << ": stopped at record " << stats.records
              << ": the ROS bag could not be written\n";
    return 2;
  }
  if (stats.write_failed || !out) {
    std::cerr << "contactfuse " << verb << ": write error on '" << (out_file.is_open() ? args.output : "<stdout>")
              << "'" << (out_file.is_open() ? write_failure_reason(args.output) : "") << "; stopped at record "
              << stats.records << '\n';
    return 2;
  }
  if (log.read_failed()) {
    std::cerr << "contactfuse " << verb << ": read error on '" << args.input << "' after record " << stats.records
              << '\n';
    return 2;
  }
  if (const auto changed = log.changed_while_read()) {
    std::cerr << "contactfuse " << verb << ": " << *changed
              << (out_file.is_open() ? " (the output file is not kept)" : "") << '\n';
    return 2;
  }
  if (bag) {
    try {
      bag->close();
    } catch (const OutputError& e) {
      std::cerr << "contactfuse " << verb << ": " << e.what() << '\n';
      return 2;
    }
  }
  if (const int status = commit_output(verb, out_file)) return status;
  if (bag)
    if (const int status = commit_output(verb, bag_file)) return status;
  return std::nullopt;
}

/// The last line on standard error: what was read, generated and written, and what went wrong.
void print_summary(const char* verb, bool run, const GenerateStats& stats) {
  std::cerr << "contactfuse " << verb << ": " << stats.records << " records read, " << stats.rejected << " rejected, "
            << stats.sensor_frames << " sensor frames, " << stats.clouds << " clouds";
  if (run) std::cerr << ", " << stats.frames << " frames written";
  if (stats.failures > 0) std::cerr << "; " << stats.failures << " generator or fusion failures";
  if (run && stats.pending_clouds > 0)
    std::cerr << "; " << stats.pending_clouds << " clouds after the last frame completed no frame";
  if (stats.dropped_points > 0)
    std::cerr << "; " << stats.dropped_points << " points without depth (NaN, in PCD files or PointCloud2) dropped";
  if (run && stats.frames_dropping_contacts > 0)
    std::cerr << "; " << stats.frames_dropping_contacts << " frames had more than max_contacts contacts and left out "
              << stats.contacts_dropped
              << ", the least massive (integrator.max_contacts; \"contacts_dropped\" in those frames)";
  if (stats.damaged) std::cerr << "; the log is damaged: it was read up to the damage reported above";
  std::cerr << '\n';
}

int generate(const char* verb, bool run, GenerateArgs& args) {
  namespace fs = std::filesystem;
  if (run)
    if (const auto refused = refuse_run_options(verb, args)) return *refused;
  RunConfig config;
  std::optional<RobotDescription> model;
  if (const auto failed = load_config_and_robot(verb, args, config, model)) return *failed;
  if (run && args.out_dir) {
    if (args.bag_out) return usage_error(verb, "--bag-out takes one log, not --out-dir");
    return run_batch(args, config, *model);
  }
  const RobotModel& robot = model->robot;
  const SensorModel& sensors = model->sensors;
  std::optional<GeneratorSet> generators;
  try {
    generators.emplace(robot, sensors, config.generators);
  } catch (const std::exception& e) {  // ModelError, InputError, SceneError; bad_alloc for absurd sizes
    return usage_error(verb, std::string("config: ") + e.what());
  }
  std::optional<LogInput> log;
  std::string topics_file;
  if (const auto failed = open_log(verb, run, args, log, topics_file)) return *failed;

  GenerateStreamOptions& options = args.stream;
  options.output_format = LogFormat::kJsonl;  // run writes frames
  if (!run)
    if (const auto error = log_output_format(args.output, args.output_format, LogFormat::kJsonl, options.output_format))
      return usage_error(verb, *error);
  options.detach_after_s = config.integrator.timeout_s;  // a source is detached when its entries have expired
  OutputFile out_file;
  std::vector<ReadFile> reads = {{"input", args.input},
                                 {"URDF", (fs::path(args.robot_dir) / "robot.urdf").string()},
                                 {"sphere model", (fs::path(args.robot_dir) / "spheres.yml").string()},
                                 {"sensor description", (fs::path(args.robot_dir) / "sensors.yml").string()}};
  if (args.config_path) reads.push_back({"config", *args.config_path});
  if (!topics_file.empty()) reads.push_back({"topic map", topics_file});
  if (const auto error = open_output(args.output, reads, out_file)) return usage_error(verb, *error);
  std::ostream& out = out_file.is_open() ? static_cast<std::ostream&>(out_file.stream()) : std::cout;
  std::optional<Integrator> integrator;
  if (run) integrator.emplace(config.integrator);
  OutputFile bag_file;
  std::optional<RosBagFrameWriter> bag;
  if (args.bag_out)
    if (const auto failed = open_bag_output(verb, args, robot, reads, bag_file, bag)) return *failed;

  GenerateStats stats;
  try {
    stats = generate_log(*log, out, std::cerr, sensors, *generators, integrator ? &*integrator : nullptr, options);
  } catch (const InputError& e) {  // a .cfl hypothesis-cloud log
    return usage_error(verb, e.what());
  }
  if (const auto failed = finish_outputs(verb, args, stats, *log, out, out_file, bag, bag_file)) return *failed;
  if (integrator)
    if (const int status = save_space_files(verb, args.frame_output, integrator->space())) return status;
  print_summary(verb, run, stats);
  return stats.rejected > 0 || stats.failures > 0 || stats.damaged ? 1 : 0;
}

/// `run --out-dir`: every log an independent task (streams/batch_run.hpp), a progress bar on a
/// terminal, each log's messages as it finishes, a summary line and OUT/summary.json (or
/// OUT/shard-I-of-N.json).
/// Set by SIGINT or SIGTERM during a batch: lock-free, so the handler may store to it.
std::atomic<bool> batch_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void stop_batch(int) { batch_stop.store(true); }

/// SIGINT and SIGTERM set batch_stop while it lives; the earlier handlers come back after.
class BatchSignals {
 public:
  BatchSignals() {
    struct sigaction action {};
    action.sa_handler = stop_batch;
    sigemptyset(&action.sa_mask);
    ::sigaction(SIGINT, &action, &old_int_);
    ::sigaction(SIGTERM, &action, &old_term_);
  }
  ~BatchSignals() {
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
  }
  BatchSignals(const BatchSignals&) = delete;
  BatchSignals& operator=(const BatchSignals&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

/// What shapes a log's frames besides the log itself: the version, the bytes of the config, of the
/// robot's files and of the topic map, and the options; --threads, --shard and the inputs do not.
/// (Meshes a URDF or a log names are not in it: docs/batch.md, "Resuming".)
std::string batch_fingerprint(const GenerateArgs& args) {
  namespace fs = std::filesystem;
  std::string text = std::string("contactfuse ") + CONTACTFUSE_VERSION + "\n";
  const auto add_file = [&](const std::string& what, const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text += what + " " + (in.is_open() ? std::to_string(bytes.size()) : std::string("absent")) + "\n" + bytes + "\n";
  };
  if (args.config_path) add_file("config", *args.config_path);
  for (const char* name : {"robot.urdf", "spheres.yml", "sensors.yml", "topics.yml"})
    add_file(name, (fs::path(args.robot_dir) / name).string());
  if (args.topics_path) add_file("topics", *args.topics_path);
  const FrameOutputOptions& f = args.frame_output;
  // Shortest round-trip numbers: two radii that differ in the 7th digit are two settings.
  const auto length = [](const std::optional<double>& m) { return m ? format_number(*m) : std::string("-"); };
  text += "strict_robot " + std::to_string(args.strict_robot) + " events " + std::to_string(f.events) +
          " track_radius_m " + length(f.track_radius_m) + " move_threshold_m " + length(f.move_threshold_m) +
          " end_after_frames " + (f.end_after_frames ? std::to_string(*f.end_after_frames) : std::string("-")) +
          " max_record_bytes " + std::to_string(args.stream.max_record_bytes) + "\n";
  return settings_fingerprint(text);
}

int run_batch(GenerateArgs& args, const RunConfig& config, const RobotDescription& model) {
  namespace fs = std::filesystem;
  LogShard shard;
  std::vector<std::string> logs;
  try {
    if (args.shard) shard = parse_shard(*args.shard);
    logs = shard_logs(list_logs(args.inputs), shard);
  } catch (const InputError& e) {
    return usage_error("run", e.what());
  }
  // Bags given by name run with the topic map (folders stand for their *.jsonl and *.cfl only).
  if (const auto bag = std::find_if(logs.begin(), logs.end(), [](const std::string& l) { return is_ros_bag(l); });
      bag != logs.end()) {
    int status = 0;
    (void)load_topics("run", args, *bag, status);
    if (status) return status;
  }
  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  const auto start = std::chrono::steady_clock::now();
  bool bar_open = false;
  BatchRunOptions options;
  options.out_dir = *args.out_dir;
  options.threads = args.threads.value_or(config.integrator.threads);
  options.stream = args.stream;
  options.stream.detach_after_s = config.integrator.timeout_s;
  options.report = [&](const BatchLogResult& r, const std::string& messages) {
    if (messages.empty() && r.error.empty()) return;
    if (bar_open) std::cerr << '\n', bar_open = false;
    std::cerr << messages;
    if (!r.error.empty()) std::cerr << r.log << ": " << r.error << '\n';
  };
  options.progress = [&](std::size_t done, std::size_t total, std::size_t frames) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rate = seconds > 0 ? static_cast<double>(frames) / seconds : 0.0;
    const double eta = done > 0 ? seconds * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
    std::ostringstream line;
    line << done << "/" << total << " logs, " << std::fixed << std::setprecision(0) << rate << " sensor frames/s, ETA "
         << std::setprecision(1) << eta << " s";
    if (terminal) {
      const std::size_t filled = total ? 30 * done / total : 30;
      std::cerr << "\r[" << std::string(filled, '#') << std::string(30 - filled, '.') << "] " << line.str() << "   "
                << (done == total ? "\n" : "") << std::flush;
      bar_open = done != total;
    } else {
      std::cerr << "contactfuse run: " << line.str() << '\n';
    }
  };
  const fs::path summary_path =
      fs::path(*args.out_dir) /
      (args.shard ? "shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".json"
                  : std::string("summary.json"));
  options.journal = batch_journal_path(summary_path.string());
  options.shard = shard;
  options.fingerprint = batch_fingerprint(args);
  BatchProgress earlier;
  if (args.resume) {
    try {
      earlier = read_batch_progress(summary_path.string(), options.journal);
    } catch (const InputError& e) {
      return usage_error("run", e.what());
    }
    for (const std::string& note : earlier.notes) std::cerr << "contactfuse run: resume: " << note << '\n';
    if (earlier.source.empty())
      std::cerr << "contactfuse run: resume: no summary or journal in " << *args.out_dir << ": every log runs\n";
    options.resume = &earlier;
    std::error_code ignored;  // the summary's own partial files a kill left (the logs' are the library's)
    for (fs::directory_iterator it(*args.out_dir, ignored), end; !ignored && it != end; it.increment(ignored))
      if (it->path().filename().string().rfind(summary_path.filename().string() + ".partial-", 0) == 0)
        fs::remove(it->path(), ignored);
  }
  options.summary = summary_path.string();  // run_logs removes an earlier one when starting anew
  // Ctrl-C or a scheduler's SIGTERM: finished logs keep their outputs, running ones stop and lose
  // theirs, and the summary below still says which is which.
  options.stop = &batch_stop;
  BatchSummary summary;
  {
    const BatchSignals signals;
    try {
      summary = run_logs(logs, model, config, options);
    } catch (const OutputError& e) {  // the output folder or the journal: the machine's, not the command's
      std::cerr << "contactfuse run: " << e.what() << '\n';
      return 2;
    } catch (const Error& e) {  // the config (checked once, before any log)
      return usage_error("run", e.what());
    }
  }
  if (bar_open) std::cerr << '\n', bar_open = false;
  if (!summary.journal_error.empty())
    std::cerr << "contactfuse run: warning: " << summary.journal_error
              << ": the logs finished after it cannot be resumed from it (the summary still lists them)\n";
  {
    WholeFile f;
    std::optional<std::string> why = f.open(summary_path.string());
    if (!why) {
      f.stream() << batch_summary_json(summary, shard);
      why = f.commit();
    }
    if (why) {  // nothing that looks like a summary stays behind; the journal stays for --resume
      std::cerr << "contactfuse run: cannot write '" << summary_path.string() << "': " << *why << "\n";
      return 2;
    }
    std::error_code ignored;  // the summary holds every entry now
    fs::remove(options.journal, ignored);
  }
  std::size_t frames_run = 0;  // the rate is of the logs run now, not of those carried over
  for (const BatchLogResult& r : summary.logs) frames_run += r.resumed ? 0 : r.stats.sensor_frames;
  std::cerr << "contactfuse run: " << summary.logs.size() << " logs";
  if (args.shard) std::cerr << " (shard " << shard.index << "/" << shard.count << ")";
  std::cerr << ", " << summary.records << " records, " << summary.rejected << " rejected, " << summary.sensor_frames
            << " sensor frames, " << summary.frames << " frames written, " << summary.failures
            << " generator or fusion failures, " << summary.errors << " logs not processed";
  if (args.resume) std::cerr << ", " << summary.resumed << " carried over from the earlier run";
  std::size_t over = 0, dropped = 0;
  for (const BatchLogResult& r : summary.logs)
    over += r.stats.frames_dropping_contacts, dropped += r.stats.contacts_dropped;
  if (over > 0)
    std::cerr << ", " << over << " frames over integrator.max_contacts (" << dropped
              << " contacts left out, the least massive; \"contacts_dropped\" in those frames)";
  std::cerr << "; " << std::fixed << std::setprecision(1) << summary.seconds << " s (" << std::setprecision(0)
            << (summary.seconds > 0 ? static_cast<double>(frames_run) / summary.seconds : 0.0)
            << " sensor frames/s); summary in " << summary_path.string() << '\n';
  if (summary.interrupted > 0) {
    std::cerr << "contactfuse run: interrupted: " << summary.logs.size() - summary.interrupted
              << " logs finished (their outputs kept), " << summary.interrupted
              << " stopped or not started (no output; status \"interrupted\" in " << summary_path.string() << ")\n";
    return 130;  // the shell's code for a run ended by SIGINT
  }
  if (summary.errors > 0) return 2;
  return summary.rejected > 0 || summary.failures > 0 || summary.damaged > 0 ? 1 : 0;
}

}  // namespace

Command add_generate_command(CLI::App& app, bool run) {
  auto args = std::make_shared<GenerateArgs>();
  const char* verb_name = run ? "run" : "generate";
  CLI::App* verb = app.add_subcommand(verb_name, run ? "generate and fuse in one process: a sensor log in, frames of\n"
                                                       "contacts out (what generate LOG | fuse - writes)"
                                                     : "turn a sensor log into hypothesis clouds (fuse's input)");
  verb->footer(kFooter);
  if (run) {
    verb->add_option("LOG", args->inputs,
                     "sensor log: JSON Lines (records below), .cfl (contactfuse convert) or a ROS\n"
                     "bag (--topics), or - for standard input; with --out-dir any number of logs,\n"
                     "a folder standing for its *.jsonl and *.cfl")
        ->required()
        ->type_name("");
    verb->add_option("--out-dir", args->out_dir,
                     "batch: each log runs as an independent task (in parallel, --threads) and\n"
                     "writes DIR/<log name>.frames.jsonl; DIR/summary.json lists every log's outcome")
        ->type_name("DIR");
    verb->add_option("--shard", args->shard,
                     "with --out-dir: only share I of N (0 <= I < N) of the logs sorted by path,\n"
                     "dealt round robin; writes DIR/shard-I-of-N.json (scripts/slurm/)")
        ->type_name("I/N");
    verb->add_flag("--resume", args->resume,
                   "with --out-dir: keep the logs an earlier, killed or interrupted run of\n"
                   "the same batch finished (their entry in DIR/summary.json or its journal\n"
                   "DIR/summary.journal verified against the log and the frames file), run\n"
                   "the others; the settings must be the same (docs/batch.md, Resuming)");
  } else {
    verb->add_option("LOG", args->input,
                     "sensor log: JSON Lines (records below), .cfl (contactfuse convert) or a ROS\nbag (--topics), or "
                     "- for standard input")
        ->required()
        ->type_name("");
  }
  verb->add_option("--robot", args->robot_dir,
                   "robot description folder: DIR/robot.urdf, DIR/spheres.yml (sphere model)\n"
                   "and DIR/sensors.yml (optional); formats in docs/robot.md")
      ->type_name("DIR")
      ->required();
  verb->add_flag("--strict-robot", args->strict_robot,
                 "a link of the sphere model that the URDF lacks is an error\n(by default its spheres are left out, "
                 "with a warning)");
  verb->add_option("--config", args->config_path,
                   "YAML: which generators run, their parameters, integrator and scene\n"
                   "(every key optional; data/config/defaults.yml has them all)")
      ->type_name("FILE");
  add_output_option(*verb, args->output, run ? "where frames go" : "where clouds go (FILE.cfl: a .cfl binary log)");
  verb->add_option("--topics", args->topics_path,
                   "a ROS bag LOG's topic map: which topic feeds which sensor (docs/ros.md);\n"
                   "default: DIR/topics.yml of --robot")
      ->type_name("FILE");
  if (run)
    verb->add_option("--bag-out", args->bag_out,
                     "also write the frames as a ROS bag for RViz: /contactfuse/contacts\n"
                     "(MarkerArray, spheres of diameter 2 sigma coloured by likelihood) and\n"
                     "/contactfuse/hypotheses (PointCloud2: x y z likelihood candidate)")
        ->type_name("FILE.bag");
  if (!run) {
    add_log_output_options(*verb, args->output_format, args->stream.zstd_level,
                           "default: cfl for FILE.cfl, else jsonl");
  }
  if (run) add_frame_output_options(*verb, args->frame_output);
  add_threads_option(*verb, args->threads, "the config's threads, else 0");
  add_max_record_option(*verb, args->stream.max_record_bytes);
  return [args, verb_name, run] { return generate(verb_name, run, *args); };
}

}  // namespace contactfuse::cli
