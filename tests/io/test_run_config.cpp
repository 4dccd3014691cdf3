// The YAML config of generate and run (include/contactfuse/io/run_config.hpp).
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "contactfuse/io/run_config.hpp"

namespace contactfuse {
namespace {

std::string write_config(const std::string& name, const std::string& text) {
  // One file per process: CTest runs the tests of this file in parallel processes.
  const auto path =
      std::filesystem::temp_directory_path() / ("contactfuse_" + name + "_" + std::to_string(::getpid()) + ".yml");
  std::ofstream(path) << text;
  return path.string();
}

std::string error_of(const std::string& text) {
  try {
    (void)load_run_config(write_config("bad", text));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(RunConfig, TheShippedDefaultsFileIsTheDefaults) {
  // data/config/defaults.yml documents every key: loading it must change nothing. Compared part by
  // part first, so that a failure says where.
  const RunConfig loaded = load_run_config(CONTACTFUSE_DATA_DIR "/config/defaults.yml");
  const RunConfig d;
  const GeneratorSetConfig &g = loaded.generators, &e = d.generators;
  EXPECT_TRUE(loaded.integrator == d.integrator);
  EXPECT_TRUE(g.tactile == e.tactile);
  EXPECT_TRUE(g.force_torque == e.force_torque);
  EXPECT_TRUE(g.range == e.range);
  EXPECT_TRUE(g.finger_pose == e.finger_pose);
  EXPECT_TRUE(g.motion == e.motion);
  EXPECT_TRUE(g.simulator == e.simulator);
  EXPECT_TRUE(g.null == e.null);
  EXPECT_TRUE(loaded == d) << "the set's own fields (scene, null boxes, swept space, threads) differ";
}

/// The keys the reader knows in `section`, from its unknown-key message ("(known: a, b, c)").
std::vector<std::string> known_keys(const std::string& yaml_with_unknown_key) {
  const std::string why = error_of(yaml_with_unknown_key);
  const std::size_t open = why.find("(known: "), close = why.rfind(')');
  EXPECT_NE(open, std::string::npos) << why;
  std::vector<std::string> keys;
  if (open == std::string::npos) return keys;
  std::string list = why.substr(open + 8, close - open - 8) + ",";
  for (std::size_t at = 0, comma; (comma = list.find(',', at)) != std::string::npos; at = comma + 2)
    keys.push_back(list.substr(at, comma - at));
  return keys;
}

TEST(RunConfig, TheShippedDefaultsFileListsEveryKeyTheReaderKnows) {
  // A key added to the reader but not to defaults.yml would still load to the defaults: this catches it.
  std::ifstream file(CONTACTFUSE_DATA_DIR "/config/defaults.yml");
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  const std::pair<const char*, const char*> sections[] = {
      {"the config", "zz: 1\n"},
      {"integrator", "integrator: {zz: 1}\n"},
      {"scene", "scene: {zz: 1}\n"},
      {"generators", "generators: {zz: 1}\n"},
      {"tactile", "generators: {tactile: {zz: 1}}\n"},
      {"force_torque", "generators: {force_torque: {zz: 1}}\n"},
      {"range", "generators: {range: {zz: 1}}\n"},
      {"finger_pose", "generators: {finger_pose: {zz: 1}}\n"},
      {"motion", "generators: {motion: {zz: 1}}\n"},
      {"simulator", "generators: {simulator: {zz: 1}}\n"},
      {"simulator.refine", "generators: {simulator: {refine: {zz: 1}}}\n"},
      {"null", "generators: {null: {zz: 1}}\n"},
  };
  std::size_t checked = 0;
  for (const auto& [section, yaml] : sections)
    for (const std::string& key : known_keys(yaml)) {
      // As a key (indented, or at the top), or commented out when its default is "unset".
      const bool listed =
          text.find("\n" + key + ":") != std::string::npos || text.find(" " + key + ":") != std::string::npos;
      EXPECT_TRUE(listed) << section << "." << key << " is not in defaults.yml";
      ++checked;
    }
  EXPECT_GT(checked, 60u) << "the known-key lists were not read";
}

TEST(RunConfig, ReadsValuesAndResolvesTheMeshAgainstTheConfigFile) {
  const std::string path = write_config("values", R"(
threads: 2
integrator: {voxel_size_m: 0.01, method: threshold, threshold: 0.7}
scene: {table: false}
generators:
  force_torque: {enabled: false, push_only: false, hand_links: [palm_link], component_floor: 0.05}
  range: {icp_max_iterations: 12, icp_max_correspondence_m: 0.02, sensor_surface: 0.8, ogm_ray_step_voxels: 0.25,
          motion_reference: previous, ogm_follows_object: false, share_lambda_m: 0.002, sensor_still_surface: 0.3}
  simulator: {mesh: objects/cup.obj, pose_noise_m: 0.02, noise_seed: 7, refine: {enabled: false, max_points: 200, max_rms_m: 0.003}}
  null: {boxes: [{min: [-1, -1, -1], max: [1, 1, 0]}]}
)");
  const RunConfig c = load_run_config(path);
  EXPECT_EQ(c.integrator.threads, 2);
  EXPECT_EQ(c.generators.threads, 2);
  EXPECT_EQ(c.integrator.voxel_size_m, 0.01);
  EXPECT_EQ(c.integrator.condensation.method, CondensationMethod::kThreshold);
  EXPECT_EQ(c.integrator.condensation.threshold, 0.7);
  EXPECT_FALSE(c.generators.table);
  EXPECT_FALSE(c.generators.force_torque.enabled);
  EXPECT_FALSE(c.generators.force_torque.config.push_only);
  EXPECT_EQ(c.generators.force_torque.config.hand_links, std::vector<std::string>{"palm_link"});
  EXPECT_EQ(c.generators.force_torque.config.component_floor, 0.05);
  EXPECT_EQ(c.generators.range.config.icp_max_iterations, 12);
  EXPECT_EQ(c.generators.range.config.icp_max_correspondence_m, 0.02);
  EXPECT_EQ(c.generators.range.config.sensor_surface, 0.8);
  EXPECT_EQ(c.generators.range.config.ogm_ray_step_voxels, 0.25);
  EXPECT_EQ(c.generators.range.config.motion_reference, MotionReference::kPrevious);
  EXPECT_FALSE(c.generators.range.config.ogm_follows_object);
  EXPECT_EQ(c.generators.range.config.share_lambda_m, 0.002);
  EXPECT_EQ(c.generators.range.config.sensor_still_surface, 0.3);
  EXPECT_EQ(c.generators.range.config.sensor_inside, RangeGeneratorConfig{}.sensor_inside)
      << "unset keys keep their defaults";
  EXPECT_EQ(c.generators.simulator_mesh, (std::filesystem::path(path).parent_path() / "objects/cup.obj").string());
  EXPECT_EQ(c.generators.simulator.config.noise_seed, 7u);
  EXPECT_FALSE(c.generators.simulator.config.refine.enabled);
  EXPECT_EQ(c.generators.simulator.config.refine.max_points, 200u);
  EXPECT_EQ(c.generators.simulator.config.refine.max_rms_m, 0.003);
  EXPECT_EQ(c.generators.simulator.config.refine.min_points, ObjectPoseRefinementConfig{}.min_points);
  ASSERT_EQ(c.generators.null_boxes.size(), 1u);
  EXPECT_EQ(c.generators.null_boxes[0].max_m, Eigen::Vector3d(1, 1, 0));
  EXPECT_TRUE(c.generators.tactile.enabled) << "untouched sections keep their defaults";
  EXPECT_NO_THROW(load_run_config(write_config("empty", ""))) << "an empty file is all defaults";
}

TEST(RunConfig, ReplaceIsAPerGeneratorSwitch) {
  const RunConfig c = load_run_config(
      write_config("replace", "generators: {force_torque: {replace: false}, tactile: {replace: true}}\n"));
  EXPECT_FALSE(c.generators.force_torque.replace) << "the default (true) turned off";
  EXPECT_TRUE(c.generators.tactile.replace);
  EXPECT_TRUE(c.generators.range.replace) << "untouched: its default";
  EXPECT_FALSE(RunConfig{} == c);
}

TEST(RunConfig, MistakesAreErrorsWithTheLine) {
  EXPECT_NE(error_of("generators:\n  tactile:\n    noise_flor: 0.1\n")
                .find(":3: unknown key 'noise_flor' in generators.tactile"),
            std::string::npos)
      << error_of("generators:\n  tactile:\n    noise_flor: 0.1\n");
  EXPECT_NE(
      error_of("generators:\n  sonar: {}\n").find("unknown key 'sonar' in generators (known: tactile, force_torque"),
      std::string::npos);
  EXPECT_NE(error_of("integrator:\n  voxel_size_m: big\n").find(":2: integrator.voxel_size_m has the wrong type"),
            std::string::npos);
  // A key given twice was taken silently (the last or the first, as yaml-cpp iterates).
  EXPECT_NE(
      error_of("threads: 1\nthreads: 2\n").find(":2: key 'threads' appears twice in the config (first at line 1)"),
      std::string::npos)
      << error_of("threads: 1\nthreads: 2\n");
  EXPECT_NE(
      error_of("integrator:\n  timeout_s: 1\n  timeout_s: 2\n").find(":3: key 'timeout_s' appears twice in integrator"),
      std::string::npos);
  EXPECT_NE(error_of("generators: {range: {icp_max_iterations: 2.5}}\n")
                .find("generators.range.icp_max_iterations has the wrong type"),
            std::string::npos)
      << "an iteration count is an integer";
  EXPECT_NE(error_of("generators: {range: {motion_reference: last}}\n")
                .find("generators.range.motion_reference must be previous or anchor"),
            std::string::npos);
  EXPECT_NE(error_of("integrator: {method: kmeans}\n").find("integrator.method must be cluster, centroid or threshold"),
            std::string::npos);
  EXPECT_NE(error_of("generators: {null: {boxes: [{min: [0, 0, 0]}]}}\n").find("a null box needs min and max"),
            std::string::npos);
  EXPECT_NE(error_of("generators: {null: {boxes: [{min: [0, 0], max: [1, 1, 1]}]}}\n").find("min must be [x, y, z]"),
            std::string::npos);
  EXPECT_NE(error_of("[1, 2]\n").find("the config must be a map"), std::string::npos);
  EXPECT_NE(error_of("a: [\n").find("malformed YAML"), std::string::npos);
  try {
    (void)load_run_config("/nonexistent/config.yml");
    ADD_FAILURE() << "a missing file loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "cannot read config file '/nonexistent/config.yml': it does not exist or is not a regular file"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace contactfuse
