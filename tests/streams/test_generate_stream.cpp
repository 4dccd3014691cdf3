// generate and run over streams (include/contactfuse/streams/generate_stream.hpp) on the shipped sample logs and on bad input.
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "contactfuse/streams/fuse_stream.hpp"
#include "contactfuse/streams/generate_stream.hpp"
#include "util/report_once.hpp"
#include "test_util.hpp"

namespace contactfuse {
namespace {

const std::string kData = CONTACTFUSE_DATA_DIR;
const std::string kLogs = kData + "/logs";

const RobotDescription& models() {
  static const RobotDescription m = load_robot_description(kData + "/robot");
  return m;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Result {
  std::string out, err;
  GenerateStats stats;
};

/// generate (run = false) or run the log text; threads for both the generators and the integrator.
Result go(const std::string& log, bool run, int threads = 0, GeneratorSetConfig config = {}) {
  config.threads = threads;
  GeneratorSet generators(models().robot, models().sensors, config);
  IntegratorConfig ic;
  ic.threads = threads;
  Integrator integrator(ic);
  std::istringstream in(log);
  std::ostringstream out, err;
  GenerateStreamOptions options;
  options.base_dir = kLogs;
  Result r;
  r.stats =
      generate_stream(in, "log.jsonl", out, err, models().sensors, generators, run ? &integrator : nullptr, options);
  r.out = out.str(), r.err = err.str();
  return r;
}

std::string last_line(const std::string& text) {
  const auto end = text.find_last_not_of('\n');
  const auto begin = text.rfind('\n', end);
  return text.substr(begin == std::string::npos ? 0 : begin + 1,
                     end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

class SampleLog : public ::testing::TestWithParam<const char*> {};

TEST_P(SampleLog, LastFramesStrongestContactIsWithin2cmOfTheTruth) {
  const std::string name = GetParam();
  const Result r = go(read_file(kLogs + "/" + name + ".jsonl"), true);
  EXPECT_EQ(r.stats.rejected, 0u) << r.err;
  EXPECT_EQ(r.stats.failures, 0u) << r.err;
  EXPECT_EQ(r.stats.pending_clouds, 0u) << "each sensor frame completes one frame";
  EXPECT_EQ(r.stats.frames, r.stats.sensor_frames);
  const nlohmann::json frame = nlohmann::json::parse(last_line(r.out));
  ASSERT_FALSE(frame["contacts"].empty()) << r.out;
  const nlohmann::json& strongest = frame["contacts"][0];  // sorted by mass
  const Eigen::Vector3d p(strongest["position"][0], strongest["position"][1], strongest["position"][2]);
  double nearest = 1e9;
  const nlohmann::json truth = nlohmann::json::parse(read_file(kLogs + "/" + name + ".truth.json"));
  ASSERT_FALSE(truth["contacts"].empty());
  for (const auto& c : truth["contacts"]) nearest = std::min(nearest, (p - Eigen::Vector3d(c[0], c[1], c[2])).norm());
  EXPECT_LT(nearest, 0.02) << name << ": strongest contact at " << p.transpose();
  // The evidence is the generator the log is about.
  const std::map<std::string, std::string> evidence = {{"tactile_touch", "tactile"},
                                                       {"force_touch", "force_torque"},
                                                       {"finger_touch", "finger_pose"},
                                                       {"camera_push", "range"}};
  const std::string& expected = evidence.at(name);
  const auto& sources = strongest["sources"];
  EXPECT_NE(std::find(sources.begin(), sources.end(), expected), sources.end()) << strongest.dump();
}

TEST_P(SampleLog, RunIsGenerateThenFuseAndDoesNotDependOnThreads) {
  const std::string log = read_file(kLogs + "/" + std::string(GetParam()) + ".jsonl");
  const Result one = go(log, true, 1), two = go(log, true, 2);
  EXPECT_EQ(one.out, two.out);
  const Result clouds1 = go(log, false, 1), clouds2 = go(log, false, 2);
  EXPECT_EQ(clouds1.out, clouds2.out);
  // The clouds through `fuse` give run's frames, bit for bit.
  Integrator integrator;
  std::istringstream in(clouds2.out);
  std::ostringstream frames, err;
  const FuseStats stats = fuse_stream(in, "clouds", frames, err, integrator);
  EXPECT_EQ(stats.rejected, 0u) << err.str();
  EXPECT_EQ(frames.str(), one.out);
}

INSTANTIATE_TEST_SUITE_P(Shipped, SampleLog,
                         ::testing::Values("tactile_touch", "force_touch", "finger_touch", "camera_push"));

TEST(GenerateStream, BadRecordsAreReportedWithTheirLineAndChangeNothing) {
  const std::string clean = read_file(kLogs + "/tactile_touch.jsonl");
  // The same log with bad lines after line 3 (t = 0) and line 9 (t = 0.1): each names its line.
  std::istringstream lines(clean);
  std::string line, dirty;
  int n = 0;
  while (std::getline(lines, line)) {
    dirty += line + "\n";
    if (++n == 3)
      dirty += "{\"t\": 0, \"type\": \"wrench\", \"wrench\": [9, 9, 9, 0, 0, 0]}\n";  // line 4: a second wrench
    if (n == 8) {
      dirty += "{\"t\": 0.05, \"type\": \"joints\", \"positions\": {}}\n";  // line 10: t = 0.05 after 0.1
      dirty += "{\"t\": 0.1, \"type\": \"tactile\", \"pad\": \"palm\"\n";  // line 11: truncated
      dirty += "\n";  // line 12: blank, not a record
    }
  }
  const Result good = go(clean, true), bad = go(dirty, true);
  EXPECT_EQ(bad.stats.rejected, 3u) << bad.err;
  EXPECT_EQ(bad.stats.records, good.stats.records + 3);
  EXPECT_NE(bad.err.find("log.jsonl:4: a second wrench record at t = 0 s"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("log.jsonl:10: time goes backwards: t = 0.05 s"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("log.jsonl:11: malformed JSON"), std::string::npos) << bad.err;
  EXPECT_EQ(bad.out, good.out) << "rejected records change nothing";
}

TEST(GenerateStream, AGeneratorThatCannotUseItsInputIsReportedAndTheOthersGoOn) {
  const std::string log =
      "{\"t\": 0, \"type\": \"joints\", \"positions\": {\"arm_joint_2\": 0.5, \"no_such_joint\": 1}}\n"
      "{\"t\": 0, \"type\": \"object_pose\", \"position\": [1, 0, 0], \"orientation\": [0, 0, 0, 1]}\n"
      "{\"t\": 0, \"type\": \"wrench\", \"wrench\": [0, 0, 0, 0, 0, 0]}\n"
      "{\"t\": 0.1, \"type\": \"object_pose\", \"mesh\": \"missing.obj\", \"position\": [1, 0, 0], \"orientation\": "
      "[0, 0, 0, 1]}\n";
  const Result r = go(log, false);
  EXPECT_EQ(r.stats.rejected, 0u) << r.err;
  EXPECT_EQ(r.stats.failures, 2u) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:2: simulator generator: the object pose names no mesh"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:4: simulator generator: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("missing.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:1: warning: "), std::string::npos) << "kinematics reports: " << r.err;
  EXPECT_NE(r.err.find("no_such_joint"), std::string::npos) << r.err;
  // force_torque, finger_pose and motion delivered at t = 0 (empty: no force, no deflection, one state).
  EXPECT_NE(r.out.find("{\"sources\":[\"force_torque\",\"finger_pose\",\"motion\"]}"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("{\"t\":0,\"source\":\"force_torque\",\"type\":\"regular\",\"points\":[],\"likelihood\":[],"
                       "\"replace\":true}"),
            std::string::npos)
      << "a sub-threshold wrench gives an empty cloud: " << r.out;
}

TEST(GenerateStream, ATactileRecordWithNoValuesIsABadRecord) {
  // A pad whose int rows · cols overflowed to 0 took {"values": []} as a whole reading. The pad here is
  // built in code (sensors.yml refuses it); the record is still refused with its line.
  SensorModel sensors = models().sensors;
  sensors.pads[0].rows = sensors.pads[0].cols = 65536;
  GeneratorSet generators(models().robot, sensors, {});
  const std::string pad = sensors.pads[0].id;
  std::istringstream in(
      "{\"t\": 0, \"type\": \"wrench\", \"wrench\": [0, 0, 0, 0, 0, 0]}\n"
      "{\"t\": 0, \"type\": \"tactile\", \"pad\": \"" +
      pad + "\", \"rows\": 65536, \"cols\": 65536, \"values\": []}\n");
  std::ostringstream out, err;
  const GenerateStats stats = generate_stream(in, "log.jsonl", out, err, sensors, generators, nullptr, {});
  EXPECT_EQ(stats.rejected, 1u) << err.str();
  EXPECT_NE(
      err.str().find("log.jsonl:2: pad \"" + pad + "\" is 65536 x 65536 taxels in the sensor model, beyond the limits"),
      std::string::npos)
      << err.str();
  EXPECT_EQ(out.str().find("\"source\":\"tactile\""), std::string::npos) << "no tactile cloud: " << out.str();
}

TEST(GenerateStream, ManyUnknownJointNamesAreWarnedAboutBoundedly) {
  // 1e5 unknown names in one record took 32 s (a linear search of the record's keys for a repeat, and
  // of the seen messages, for each), and every message was remembered for the rest of the run.
  constexpr int kNames = 100000;
  std::string log;
  for (int frame = 0; frame < 3; ++frame) {  // the same names again, then other ones
    const std::string prefix = frame < 2 ? "ghost_" : "other_";
    log += "{\"t\": " + std::to_string(frame) + ", \"type\": \"joints\", \"positions\": {";
    for (int i = 0; i < kNames; ++i) log += (i ? ", \"" : "\"") + prefix + std::to_string(i) + "\": 0";
    log += "}}\n";
  }
  GeneratorSetConfig config;
  config.finger_pose.enabled = config.motion.enabled = false;
  const Result r = go(log, false, 0, config);
  EXPECT_EQ(r.stats.rejected, 0u);
  std::size_t warnings = 0, unlisted = 0;
  for (std::size_t at = r.err.find("warning: "); at != std::string::npos; at = r.err.find("warning: ", at + 1))
    ++warnings;
  for (std::size_t at = r.err.find("are not listed"); at != std::string::npos;
       at = r.err.find("are not listed", at + 1))
    ++unlisted;
  EXPECT_EQ(warnings, ReportOnce::kMaxRemembered + 1) << "the first ones, then one line for the rest";
  EXPECT_EQ(unlisted, 1u);
  EXPECT_NE(r.err.find("log.jsonl:1: warning: unknown joint 'ghost_0' ignored"), std::string::npos);
  EXPECT_EQ(r.err.find("other_"), std::string::npos) << "nothing past the limit";
}

TEST(GenerateStream, TheConfigChoosesWhichGeneratorsRun) {
  const std::string log = read_file(kLogs + "/force_touch.jsonl");
  GeneratorSetConfig config;
  config.motion.enabled = false;
  config.force_torque.config.source = "wrist";
  config.null_boxes.push_back({Eigen::Vector3d(-0.1, -0.1, -0.1), Eigen::Vector3d(0.1, 0.1, -0.09)});
  const Result r = go(log, false, 0, config);
  EXPECT_EQ(r.out.find("\"source\":\"motion\""), std::string::npos);
  EXPECT_NE(r.out.find("\"source\":\"wrist\""), std::string::npos);
  EXPECT_NE(r.out.find("\"source\":\"null_space\",\"type\":\"null\""), std::string::npos);
  EXPECT_EQ(r.stats.clouds, r.stats.sensor_frames * 3) << "wrist, finger_pose and null every frame";
}

TEST(GenerateStream, AReplacingGeneratorsCloudsCarryTheFlagAndOnlyItsNewestCloudCounts) {
  const std::string log = read_file(kLogs + "/force_touch.jsonl");
  GeneratorSetConfig config;  // force_torque replaces by default
  ASSERT_TRUE(config.force_torque.replace);
  const Result clouds = go(log, false, 0, config);
  std::size_t flagged = 0, other = 0;
  std::istringstream lines(clouds.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("\"source\":\"force_torque\"") == std::string::npos || line.find("\"points\"") == std::string::npos)
      continue;
    (line.find("\"replace\":true") != std::string::npos ? flagged : other) += 1;
  }
  EXPECT_GT(flagged, 0u);
  EXPECT_EQ(other, 0u) << "every force-torque cloud replaces";
  // Fused: the space then holds only the newest force-torque cloud's voxels.
  GeneratorSetConfig piling = config;
  piling.force_torque.replace = false;  // the seed: every cloud stays until it expires
  const Result plain = go(log, true, 0, piling), replacing = go(log, true, 0, config);
  EXPECT_NE(plain.out, replacing.out) << "older single-contact clouds no longer pile up";
}

TEST(GenerateStream, SweptSpaceIsNullAndDoesNotVetoTheTouch) {
  // The hand moves 5 cm along -y before touching: the space its palm passed through is free.
  const std::string log = read_file(kLogs + "/force_touch.jsonl");
  GeneratorSetConfig config;
  config.null_swept = true;
  config.null_swept_links = {"palm_link"};  // fingers (r ≈ 1 cm) are thinner than the 1 cm margin
  const Result clouds = go(log, false, 0, config);
  std::vector<std::size_t> sizes;
  std::istringstream lines(clouds.out);
  for (std::string line; std::getline(lines, line);)
    if (line.find("\"source\":\"null_space\"") != std::string::npos)
      sizes.push_back(nlohmann::json::parse(line)["points"].size());
  ASSERT_EQ(sizes.size(), clouds.stats.sensor_frames);
  EXPECT_GT(sizes.front(), 0u);
  EXPECT_GT(sizes.back(), sizes.front()) << "the swept space grows while the hand moves";
  EXPECT_EQ(sizes.back(), sizes[5]) << "and stops growing when it stops (tick 5 on)";
  // The touch is on the finger's surface, outside the swept interior: it survives the veto.
  const Result run = go(log, true, 0, config);
  const nlohmann::json frame = nlohmann::json::parse(last_line(run.out));
  ASSERT_FALSE(frame["contacts"].empty());
  const Eigen::Vector3d p(frame["contacts"][0]["position"][0], frame["contacts"][0]["position"][1],
                          frame["contacts"][0]["position"][2]);
  const nlohmann::json truth = nlohmann::json::parse(read_file(kLogs + "/force_touch.truth.json"));
  EXPECT_LT((p - Eigen::Vector3d(truth["contacts"][0][0], truth["contacts"][0][1], truth["contacts"][0][2])).norm(),
            0.02);
}

TEST(GenerateStream, ASensorThatGoesQuietIsDetachedAndFramesGoOn) {
  // Tactile reports until t = 0.5 s, the wrench until 2.5 s: without the detach, no frame after 0.5 s.
  std::string log;
  for (int k = 0; k <= 25; ++k) {
    const std::string t = std::to_string(k * 0.1);
    log += "{\"t\": " + t + ", \"type\": \"wrench\", \"wrench\": [0, 0, 0, 0, 0, 0]}\n";
    if (k <= 5) {
      std::string values = "[0";
      for (int i = 1; i < 24; ++i) values += ", 0";
      log += "{\"t\": " + t +
             ", \"type\": \"tactile\", \"pad\": \"finger_1_tip\", \"rows\": 8, \"cols\": 3, \"values\": " + values +
             "]}\n";
    }
  }
  const Result clouds = go(log, false), frames = go(log, true);
  EXPECT_EQ(frames.stats.rejected + frames.stats.failures, 0u) << frames.err;
  EXPECT_NE(clouds.out.find("\"source\":\"tactile\",\"detach\":true}"), std::string::npos) << clouds.out;
  // Frames at t = 0 ... 0.5, then from the detach (1.6 s: silent for more than the 1 s timeout) on.
  EXPECT_EQ(frames.stats.frames, 6u + 10u) << frames.out;
  EXPECT_NE(frames.out.find("{\"t\":2.5,"), std::string::npos) << frames.out;
  Integrator integrator;
  std::istringstream in(clouds.out);
  std::ostringstream fused, err;
  (void)fuse_stream(in, "clouds", fused, err, integrator);  // the output is what is compared
  EXPECT_EQ(fused.str(), frames.out) << err.str();
}

// Multi-rate sensors: a 100 Hz wrench with 10 Hz joints. The joint generators (motion, finger_pose)
// deliver on every sensor frame from the newest joint state while it is at most joints_hold_s old, so
// every wrench makes a frame; with no holding only the joint-rate frames come out.
TEST(GenerateStream, AWrenchFasterThanTheJointsMakesAFrameEveryWrench) {
  std::string log;
  const std::string joints = R"("positions": {"arm_joint_1": 0.3, "arm_joint_2": 0.6, "arm_joint_4": -0.9})";
  for (int k = 0; k <= 30; ++k) {
    const std::string t = std::to_string(k * 0.01);
    if (k % 10 == 0) log += "{\"t\": " + t + ", \"type\": \"joints\", " + joints + "}\n";
    log += "{\"t\": " + t + ", \"type\": \"wrench\", \"wrench\": [0, 0, 0, 0, 0, 0]}\n";
  }
  GeneratorSetConfig held;
  const Result frames = go(log, true, 1, held);
  EXPECT_EQ(frames.stats.rejected + frames.stats.failures, 0u) << frames.err;
  EXPECT_EQ(frames.stats.sensor_frames, 31u);
  EXPECT_EQ(frames.stats.frames, 31u) << frames.out;  // one a wrench
  GeneratorSetConfig waiting;
  waiting.joints_hold_s = 0.0;  // no holding: frames wait for the joint generators
  const Result joint_rate = go(log, true, 1, waiting);
  EXPECT_EQ(joint_rate.stats.frames, 4u) << joint_rate.out;  // t = 0, 0.1, 0.2, 0.3
  GeneratorSetConfig short_hold;
  short_hold.joints_hold_s = 0.05;  // joints 0.06 s old are too old: frames wait again
  const Result some = go(log, true, 1, short_hold);
  EXPECT_GT(some.stats.frames, 4u);
  EXPECT_LT(some.stats.frames, 31u);
  // The held clouds are those generate writes too: generate | fuse gives run's frames.
  const Result clouds = go(log, false, 1, held);
  Integrator integrator;
  std::istringstream in(clouds.out);
  std::ostringstream fused, err;
  (void)fuse_stream(in, "clouds", fused, err, integrator);
  EXPECT_EQ(fused.str(), frames.out) << err.str();
}

TEST(GenerateStream, TheForceTorqueOffsetIsLearntOnFreeReadingsAndTakenOffAPush) {
  // A 5 N push on finger 1's tip, read with a 0.8 N offset across its lever arm that the sensor had before the
  // push too: the line of action through the offset reading passes centimetres off the tip.
  const RobotModel& robot = models().robot;
  const JointValues joints{{"arm_joint_2", 0.6}, {"arm_joint_4", -0.9}, {"finger_1_proximal_joint", 0.7}};
  const LinkPoses poses = robot.forward_kinematics(joints);
  const Eigen::Isometry3d& tip = poses[static_cast<std::size_t>(robot.link_index("finger_1_distal"))];
  const Eigen::Vector3d normal = tip.linear() * Eigen::Vector3d(std::cos(0.5), std::sin(0.5), 0.0);
  const Eigen::Vector3d p = tip * Eigen::Vector3d(0, 0, 0.0275) + 0.0099 * normal, f = -5.0 * normal;
  const Eigen::Isometry3d& sensor = poses[static_cast<std::size_t>(models().sensors.force_torque_link)];
  const Eigen::Vector3d offset = 0.8 * (p - sensor.translation()).cross(f).normalized();  // turns the line most
  const Eigen::Vector3d push_f = sensor.linear().transpose() * (f + offset),
                        push_t = sensor.linear().transpose() * (p - sensor.translation()).cross(f),
                        free_f = sensor.linear().transpose() * offset;
  std::string log;
  std::string positions = "{";
  for (const auto& [name, value] : joints)
    positions += (positions.size() > 1 ? ", \"" : "\"") + name + "\": " + std::to_string(value);
  positions += "}";
  const auto vec = [](const Eigen::Vector3d& v) {
    std::ostringstream o;
    o.precision(17);
    o << v.x() << ", " << v.y() << ", " << v.z();
    return o.str();
  };
  for (int k = 0; k < 10; ++k) {
    const std::string t = std::to_string(0.1 * k);
    log += "{\"t\": " + t + ", \"type\": \"joints\", \"positions\": " + positions + "}\n";
    log += "{\"t\": " + t + ", \"type\": \"wrench\", \"wrench\": [" +
           (k < 5 ? vec(free_f) + ", 0, 0, 0" : vec(push_f) + ", " + vec(push_t)) + "]}\n";
  }
  const auto nearest_of_last_cloud = [&](const GeneratorSetConfig& config) {
    const Result r = go(log, false, 1, config);
    EXPECT_EQ(r.stats.rejected + r.stats.failures, 0u) << r.err;
    double nearest = 1e9;
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
      const nlohmann::json j = nlohmann::json::parse(line);
      if (j.value("source", "") != "force_torque" || j.value("t", 0.0) < 0.85) continue;
      for (const auto& q : j.at("points")) nearest = std::min(nearest, (Eigen::Vector3d(q[0], q[1], q[2]) - p).norm());
    }
    return nearest;
  };
  GeneratorSetConfig tared;
  tared.tactile.enabled = tared.range.enabled = tared.finger_pose.enabled = tared.motion.enabled = false;
  tared.simulator.enabled = tared.null.enabled = false;
  EXPECT_LT(nearest_of_last_cloud(tared), 0.003) << "the offset learnt on the five free readings";
  GeneratorSetConfig raw = tared;
  raw.force_torque.config.bias.enabled = false;  // the seed: the reading is the contact's wrench
  EXPECT_GT(nearest_of_last_cloud(raw), 0.005);
}

TEST(GenerateStream, TheGeneratorSetRefusesConfigsThatCannotWork) {
  const auto error_of = [](const GeneratorSetConfig& c) {
    try {
      GeneratorSet set(models().robot, models().sensors, c);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  GeneratorSetConfig empty;
  empty.tactile.config.source = "";
  EXPECT_NE(error_of(empty).find("tactile generator: source must not be empty"), std::string::npos);
  GeneratorSetConfig twice;
  twice.motion.config.source = "tactile";
  EXPECT_NE(error_of(twice).find("motion and tactile generators both use source 'tactile'"), std::string::npos);
  GeneratorSetConfig fine;
  fine.motion.config.spacing_m = 1e-9;
  EXPECT_NE(error_of(fine).find("at least 1e-4 m"), std::string::npos);
  GeneratorSetConfig floor;
  floor.force_torque.config.force_noise_floor_n = 0.0;
  EXPECT_NE(error_of(floor).find("force_noise_floor_n must be > 0"), std::string::npos);
  GeneratorSetConfig step;
  step.force_torque.config.sample_step_m = 1e-20;
  EXPECT_NE(error_of(step).find("sample_step_m must be at least 1e-6 m"), std::string::npos);
}

TEST(GenerateStream, ASceneRecordIsTheConfigsSceneGivenByTheLogBeforeTheFirstView) {
  const std::string log = read_file(kLogs + "/camera_push.jsonl");
  const auto run_with = [&](const std::string& text, const GeneratorSetConfig& config,
                            GeneratorSetConfig* after = nullptr) {
    GeneratorSet generators(models().robot, models().sensors, config);
    Integrator integrator{IntegratorConfig{}};
    std::istringstream in(text);
    std::ostringstream out, err;
    GenerateStreamOptions options;
    options.base_dir = kLogs;
    Result r;
    r.stats = generate_stream(in, "log.jsonl", out, err, models().sensors, generators, &integrator, options);
    r.out = out.str(), r.err = err.str();
    if (after) *after = generators.config();
    return r;
  };
  // A table 3 cm up (through the box's lower part) and a wall behind the box, from the config ...
  GeneratorSetConfig configured;
  configured.table_height_m = 0.03;
  NullBox wall;
  wall.min_m = {1.15, -0.5, 0.0}, wall.max_m = {1.2, 0.5, 0.5};
  configured.scene_boxes = {wall};
  const Result from_config = run_with(log, configured);
  // ... and from the log's scene record: the same frames, byte for byte.
  const std::string scene =
      R"({"t": 0, "type": "scene", "table_height_m": 0.03, "boxes": [{"min": [1.15, -0.5, 0], "max": [1.2, 0.5, 0.5]}]})";
  GeneratorSetConfig applied;
  const Result from_log = run_with(scene + "\n" + log, GeneratorSetConfig{}, &applied);
  EXPECT_EQ(from_log.stats.rejected, 0u) << from_log.err;
  EXPECT_EQ(from_log.stats.sensor_frames, from_config.stats.sensor_frames) << "a scene record opens no frame";
  EXPECT_EQ(from_log.out, from_config.out);
  EXPECT_EQ(applied.table_height_m, 0.03);
  EXPECT_EQ(applied.scene_boxes, configured.scene_boxes);
  EXPECT_TRUE(applied.table) << "a field the record leaves out keeps the config's";
  // After the first view the grid is built: the record is refused on its line, and nothing changes.
  const Result plain = run_with(log, GeneratorSetConfig{});
  std::size_t lines = 0;
  for (const char ch : log) lines += ch == '\n';
  const std::string late = R"({"t": 0.9, "type": "scene", "table_height_m": 0.03})";
  GeneratorSetConfig unchanged;
  const Result refused = run_with(log + late + "\n", GeneratorSetConfig{}, &unchanged);
  EXPECT_EQ(refused.stats.rejected, 1u);
  EXPECT_NE(refused.err.find("log.jsonl:" + std::to_string(lines + 1) +
                             ": a scene record after the range generator's first view"),
            std::string::npos)
      << refused.err;
  EXPECT_EQ(refused.out, plain.out);
  EXPECT_EQ(unchanged.table_height_m, 0.0);
}

TEST(GenerateStream, MangledLogsAreReportedNeverCrash) {
  // Every line of two shipped logs cut short, a byte flipped, or a digit swapped for a letter, 400
  // mangled logs in all (40 under the sanitizers; the fuzz targets mangle far more there): each bad
  // record is reported and skipped; nothing throws out of the stream.
  std::mt19937_64 rng(11);
  for (const char* name : {"tactile_touch", "finger_touch"}) {
    const std::string clean = read_file(kLogs + "/" + std::string(name) + ".jsonl");
    for (int trial = 0; trial < test::sized(200, 20); ++trial) {
      std::istringstream lines(clean);
      std::string mangled, line;
      std::size_t n = 0;
      while (std::getline(lines, line)) {
        ++n;
        if (rng() % 4 == 0 && !line.empty()) {
          const std::size_t at = rng() % line.size();
          switch (rng() % 3) {
            case 0: line.resize(at); break;
            case 1:
              line[at] = static_cast<char>(rng() % 256);
              if (line[at] == '\n') line[at] = ' ';
              break;
            default: line[at] = "9e-]x,\"{"[rng() % 8]; break;
          }
        }
        mangled += line + "\n";
      }
      Result r;
      ASSERT_NO_THROW(r = go(mangled, (trial % 2) == 1)) << name << " trial " << trial;
      EXPECT_LE(r.stats.records, n);
      std::size_t messages = 0;
      for (std::size_t at = r.err.find("log.jsonl:"); at != std::string::npos; at = r.err.find("log.jsonl:", at + 1))
        ++messages;
      EXPECT_GE(messages, r.stats.rejected) << "every rejection has its line";
    }
  }
}

TEST(GenerateStream, AnUnknownJointIsReportedOnceWhereItFirstAppears) {
  const std::string log =
      "{\"t\": 0, \"type\": \"joints\", \"positions\": {\"arm_joint_1\": 0.1}}\n"
      "{\"t\": 0.1, \"type\": \"joints\", \"positions\": {\"elbow_typo\": 0.2}}\n"
      "{\"t\": 0.2, \"type\": \"joints\", \"positions\": {\"elbow_typo\": 0.3}}\n";
  GeneratorSetConfig only_joints;  // no generator needs link poses: the report must come anyway
  only_joints.motion.enabled = only_joints.finger_pose.enabled = false;
  const Result r = go(log, false, 0, only_joints);
  const auto first = r.err.find("elbow_typo");
  ASSERT_NE(first, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("elbow_typo", first + 1), std::string::npos) << "once: " << r.err;
  EXPECT_NE(r.err.find("log.jsonl:2: warning: "), std::string::npos) << r.err;
}

}  // namespace
}  // namespace contactfuse
