// The sensor-level C API through libcontactfuse_pipeline.so: the shipped sensor logs, one
// cf_pipeline_step a sensor frame (read here with nlohmann::json, not the library's reader), give the
// frames `run` writes, byte for byte; bad readings are refused and change nothing. The reference is
// the C++ run job (generate_log), linked statically beside the shared library: its symbols are local
// to the .so, so the two copies do not meet.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "contactfuse/io/run_config.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/pipeline.h"
#include "contactfuse/streams/generate_stream.hpp"
#include "contactfuse/streams/log_input.hpp"

namespace {

const std::string kData = CONTACTFUSE_DATA_DIR;

/// `contactfuse run LOG --robot data/robot --config data/config/defaults.yml [--events]`'s output.
std::string run_output(const std::string& log, bool events) {
  contactfuse::RunConfig config = contactfuse::load_run_config(kData + "/config/defaults.yml");
  config.integrator.tracking.enabled = events;
  const contactfuse::RobotDescription model = contactfuse::load_robot_description(kData + "/robot");
  contactfuse::GeneratorSet generators(model.robot, model.sensors, config.generators);
  contactfuse::Integrator integrator(config.integrator);
  contactfuse::LogInput in = contactfuse::LogInput::open(log);
  contactfuse::GenerateStreamOptions options;
  options.base_dir = log.substr(0, log.rfind('/'));
  options.detach_after_s = config.integrator.timeout_s;
  std::ostringstream out, err;
  (void)contactfuse::generate_log(in, out, err, model.sensors, generators, &integrator, options);
  EXPECT_EQ(err.str(), "");
  return out.str();
}

/// An ASCII PCD's x y z, as float32 like PCL's reader keeps them.
void read_pcd(const std::string& path, std::vector<double>& x, std::vector<double>& y, std::vector<double>& z) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line.rfind("DATA", 0) != 0) {
  }
  float a, b, c;
  while (in >> a >> b >> c) x.push_back(a), y.push_back(b), z.push_back(c);
}

/// The readings of one "t" of a sensor log, with the storage their pointers point into.
struct Step {
  cf_readings r{};
  std::vector<std::string> joint_names;
  std::vector<const char*> joint_name_ptrs;
  std::vector<double> joint_values;
  std::vector<std::string> pads;
  std::vector<std::vector<double>> taxels;
  std::vector<cf_tactile> tactile;
  std::vector<double> x, y, z;
  std::string mesh;

  const cf_readings& readings() {
    joint_name_ptrs.clear();
    for (const std::string& n : joint_names) joint_name_ptrs.push_back(n.c_str());
    r.joint_count = joint_names.size(), r.joint_names = joint_name_ptrs.data(), r.joint_values = joint_values.data();
    tactile.clear();
    for (std::size_t k = 0; k < pads.size(); ++k)
      tactile.push_back({pads[k].c_str(), taxels[k].size(), taxels[k].data()});
    r.tactile_count = tactile.size(), r.tactile = tactile.data();
    r.point_count = x.size(), r.x_m = x.data(), r.y_m = y.data(), r.z_m = z.data();
    if (r.has_object && !mesh.empty()) r.object_mesh = mesh.c_str();
    return r;
  }
};

std::vector<Step> steps_of(const std::string& log) {
  const std::string folder = log.substr(0, log.rfind('/'));
  std::map<double, Step> steps;
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line);
    const double t = j["t"];
    auto [it, fresh] = steps.try_emplace(t);
    Step& s = it->second;
    if (fresh) cf_readings_default(&s.r), s.r.t_s = t;
    const std::string type = j["type"];
    if (type == "joints") {
      for (const auto& [name, value] : j["positions"].items())
        s.joint_names.push_back(name), s.joint_values.push_back(value);
    } else if (type == "hand") {
      if (j.contains("commanded")) s.r.hand_commanded = j["commanded"].get<bool>() ? 1 : 0;
      if (j.contains("actuated")) s.r.hand_actuated = j["actuated"].get<bool>() ? 1 : 0;
    } else if (type == "wrench") {
      s.r.has_wrench = 1;
      for (int k = 0; k < 3; ++k) s.r.force_n[k] = j["wrench"][k], s.r.torque_nm[k] = j["wrench"][k + 3];
    } else if (type == "tactile") {
      s.pads.push_back(j["pad"]);
      s.taxels.push_back(j["values"].get<std::vector<double>>());
    } else if (type == "points") {
      s.r.has_points = 1;
      s.r.points_in_root_frame = j.value("frame", "camera") == "root";
      if (j.contains("pcd")) {
        read_pcd(folder + "/" + j["pcd"].get<std::string>(), s.x, s.y, s.z);
      } else {
        for (const auto& p : j["points"]) s.x.push_back(p[0]), s.y.push_back(p[1]), s.z.push_back(p[2]);
      }
    } else if (type == "object_pose") {
      s.r.has_object = 1;
      if (j.contains("mesh")) s.mesh = folder + "/" + j["mesh"].get<std::string>();
      for (int k = 0; k < 3; ++k) s.r.object_position_m[k] = j["position"][k];
      for (int k = 0; k < 4; ++k) s.r.object_orientation_xyzw[k] = j["orientation"][k];
    } else {
      ADD_FAILURE() << log << ": record type " << type << " is not handled by this test";
    }
  }
  std::vector<Step> out;
  for (auto& [t, s] : steps) out.push_back(std::move(s));
  return out;
}

class PipelineLog : public ::testing::TestWithParam<const char*> {};

TEST_P(PipelineLog, StepsGiveTheFramesRunWrites) {
  const std::string log = kData + "/logs/" + GetParam() + ".jsonl";
  for (const int events : {0, 1}) {
    const std::string expected = run_output(log, events != 0);  // once: the threads do not change it
    for (const int threads : {1, 2}) {
      cf_pipeline* p = nullptr;
      ASSERT_EQ(
          cf_pipeline_create((kData + "/robot").c_str(), (kData + "/config/defaults.yml").c_str(), threads, events, &p),
          CF_OK)
          << cf_last_error();
      if (threads == 2) {  // a default scene changes nothing: the frames below are still run's
        cf_scene none;
        cf_scene_default(&none);
        ASSERT_EQ(cf_pipeline_set_scene(p, &none), CF_OK) << cf_last_error();
      }
      std::string text;
      std::size_t contacts = 0;
      for (Step& step : steps_of(log)) {
        std::size_t frames = 0;
        ASSERT_EQ(cf_pipeline_step(p, &step.readings(), &frames), CF_OK) << cf_last_error();
        EXPECT_STREQ(cf_pipeline_messages(p), "") << "t = " << step.r.t_s;
        for (std::size_t i = 0; i < frames; ++i) {
          const char* json = nullptr;
          std::size_t length = 0;
          ASSERT_EQ(cf_pipeline_frame_json(p, i, &json, &length), CF_OK);
          text.append(json, length);
          contacts += cf_pipeline_frame_contact_count(p, i);
          EXPECT_EQ(cf_pipeline_frame_time(p, i), step.r.t_s);
        }
        cf_contact c;
        EXPECT_EQ(cf_pipeline_frame_contact(p, frames, 0, &c), CF_INVALID_ARGUMENT);  // past the step's frames
      }
      cf_pipeline_destroy(p);
      EXPECT_GT(contacts, 0u);
      EXPECT_EQ(text, expected) << GetParam() << ": events " << events << ", threads " << threads;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedLogs, PipelineLog,
                         ::testing::Values("camera_push", "finger_touch", "force_touch", "tactile_touch"));

/// camera_push through the C pipeline, with `scene` set before the first step; its frames' JSON.
std::string camera_push_frames(const cf_scene* scene) {
  cf_pipeline* p = nullptr;
  EXPECT_EQ(cf_pipeline_create((kData + "/robot").c_str(), (kData + "/config/defaults.yml").c_str(), 1, 0, &p), CF_OK);
  if (scene != nullptr) {
    EXPECT_EQ(cf_pipeline_set_scene(p, scene), CF_OK) << cf_last_error();
  }
  std::string text;
  for (Step& step : steps_of(kData + "/logs/camera_push.jsonl")) {
    std::size_t frames = 0;
    EXPECT_EQ(cf_pipeline_step(p, &step.readings(), &frames), CF_OK) << cf_last_error();
    for (std::size_t i = 0; i < frames; ++i) {
      const char* json = nullptr;
      std::size_t length = 0;
      EXPECT_EQ(cf_pipeline_frame_json(p, i, &json, &length), CF_OK);
      text.append(json, length);
    }
  }
  cf_scene late;
  cf_scene_default(&late);
  late.table_height_m = 0.1;
  EXPECT_EQ(cf_pipeline_set_scene(p, &late), CF_INVALID_INPUT) << "after the range generator's first view";
  EXPECT_NE(std::string(cf_last_error()).find("first view"), std::string::npos) << cf_last_error();
  cf_pipeline_destroy(p);
  return text;
}

TEST(CapiPipeline, TheSceneSetBeforeTheFirstViewIsTheLogsSceneRecord) {
  // A shelf box and the table 4 cm up: the frames are run's on the log with that scene record first.
  const double shelf[6] = {0.2, -0.6, 0.0, 0.3, -0.5, 0.4};
  cf_scene scene;
  cf_scene_default(&scene);
  scene.table_height_m = 0.04;
  scene.replace_boxes = 1, scene.box_count = 1, scene.boxes = shelf;
  const std::string with_scene = camera_push_frames(&scene);
  std::ifstream in(kData + "/logs/camera_push.jsonl");
  std::ostringstream log;
  log << "{\"t\": 0, \"type\": \"scene\", \"table_height_m\": 0.04, "
         "\"boxes\": [{\"min\": [0.2, -0.6, 0.0], \"max\": [0.3, -0.5, 0.4]}]}\n"
      << in.rdbuf();
  std::string text = log.str();  // its mesh path is relative to its folder: made absolute
  for (std::size_t at = 0; (at = text.find("\"../objects/", at)) != std::string::npos;)
    text.replace(at, 12, "\"" + kData + "/objects/");
  const std::string path = ::testing::TempDir() + "camera_push_scene.jsonl";
  std::ofstream(path) << text;
  // The log's PCD is relative to its folder: copy it beside.
  std::ifstream pcd(kData + "/logs/camera_push_first_view.pcd", std::ios::binary);
  std::ofstream(::testing::TempDir() + "camera_push_first_view.pcd", std::ios::binary) << pcd.rdbuf();
  EXPECT_EQ(with_scene, run_output(path, false));
  EXPECT_NE(with_scene, run_output(kData + "/logs/camera_push.jsonl", false)) << "the scene changed something";
  cf_pipeline* p = nullptr;
  ASSERT_EQ(cf_pipeline_create((kData + "/robot").c_str(), nullptr, 1, 0, &p), CF_OK);
  cf_scene bad;
  cf_scene_default(&bad);
  bad.table = 2;
  EXPECT_EQ(cf_pipeline_set_scene(p, &bad), CF_INVALID_INPUT);
  cf_scene_default(&bad);
  bad.replace_boxes = 1, bad.box_count = 1, bad.boxes = nullptr;
  EXPECT_EQ(cf_pipeline_set_scene(p, &bad), CF_INVALID_ARGUMENT);
  const double inverted[6] = {0.3, 0, 0, 0.2, 1, 1};
  bad.boxes = inverted;
  EXPECT_EQ(cf_pipeline_set_scene(p, &bad), CF_INVALID_INPUT) << "min must be below max";
  EXPECT_EQ(cf_pipeline_set_scene(p, nullptr), CF_INVALID_ARGUMENT);
  cf_pipeline_destroy(p);
}

TEST(CapiPipeline, BadReadingsAreRefusedAndChangeNothing) {
  cf_pipeline* p = nullptr;
  ASSERT_EQ(cf_pipeline_create((kData + "/robot").c_str(), nullptr, 1, 1, &p), CF_OK) << cf_last_error();
  std::vector<Step> steps = steps_of(kData + "/logs/tactile_touch.jsonl");
  ASSERT_GE(steps.size(), 3u);
  ASSERT_EQ(cf_pipeline_step(p, &steps[0].readings(), nullptr), CF_OK);

  cf_readings bad = steps[1].readings();
  bad.t_s = steps[0].r.t_s;  // not after the previous step
  EXPECT_EQ(cf_pipeline_step(p, &bad, nullptr), CF_INVALID_INPUT);
  EXPECT_NE(std::string(cf_last_error()).find("not after the previous step"), std::string::npos) << cf_last_error();
  bad = steps[1].readings();
  bad.force_n[1] = NAN;
  EXPECT_EQ(cf_pipeline_step(p, &bad, nullptr), CF_INVALID_INPUT);
  bad = steps[1].readings();
  bad.hand_actuated = 7;
  EXPECT_EQ(cf_pipeline_step(p, &bad, nullptr), CF_INVALID_INPUT);
  EXPECT_NE(std::string(cf_last_error()).find("hand_actuated"), std::string::npos);
  bad = steps[1].readings();
  bad.joint_names = nullptr;
  EXPECT_EQ(cf_pipeline_step(p, &bad, nullptr), CF_INVALID_INPUT);
  bad = steps[1].readings();
  const double wrong[2] = {0, 1};
  const cf_tactile short_pad{"finger_1_tip", 2, wrong};
  bad.tactile = &short_pad, bad.tactile_count = 1;
  EXPECT_EQ(cf_pipeline_step(p, &bad, nullptr), CF_INVALID_INPUT);
  EXPECT_NE(std::string(cf_last_error()).find("taxels"), std::string::npos) << cf_last_error();
  EXPECT_EQ(cf_pipeline_step(p, nullptr, nullptr), CF_INVALID_ARGUMENT);
  EXPECT_EQ(cf_pipeline_step(nullptr, &steps[1].readings(), nullptr), CF_INVALID_ARGUMENT);

  // None of those was taken: the rest of the log gives what a fresh pipeline gives it.
  cf_pipeline* fresh = nullptr;
  ASSERT_EQ(cf_pipeline_create((kData + "/robot").c_str(), nullptr, 1, 1, &fresh), CF_OK);
  ASSERT_EQ(cf_pipeline_step(fresh, &steps[0].readings(), nullptr), CF_OK);
  for (std::size_t k = 1; k < steps.size(); ++k) {
    std::size_t a = 0, b = 0;
    ASSERT_EQ(cf_pipeline_step(p, &steps[k].readings(), &a), CF_OK) << cf_last_error();
    ASSERT_EQ(cf_pipeline_step(fresh, &steps[k].readings(), &b), CF_OK);
    ASSERT_EQ(a, b);
    for (std::size_t i = 0; i < a; ++i) {
      const char *ja = nullptr, *jb = nullptr;
      ASSERT_EQ(cf_pipeline_frame_json(p, i, &ja, nullptr), CF_OK);
      const std::string first = ja;
      ASSERT_EQ(cf_pipeline_frame_json(fresh, i, &jb, nullptr), CF_OK);
      EXPECT_EQ(first, jb);
    }
  }
  cf_pipeline_destroy(p);
  cf_pipeline_destroy(fresh);
}

TEST(CapiPipeline, ARobotFolderThatCannotBeUsedIsAnErrorWithItsName) {
  cf_pipeline* p = reinterpret_cast<cf_pipeline*>(1);
  EXPECT_NE(cf_pipeline_create((kData + "/no_such_robot").c_str(), nullptr, -1, 0, &p), CF_OK);
  EXPECT_EQ(p, nullptr);
  EXPECT_NE(std::string(cf_last_error()).find("no_such_robot"), std::string::npos) << cf_last_error();
  EXPECT_EQ(cf_pipeline_create(nullptr, nullptr, -1, 0, &p), CF_INVALID_ARGUMENT);
  EXPECT_EQ(cf_pipeline_create((kData + "/robot").c_str(), nullptr, -5, 0, &p), CF_INVALID_INPUT) << cf_last_error();
}

}  // namespace
