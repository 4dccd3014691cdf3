// Generators that are not built in (generators/generator.hpp): registered by name and named in a
// run config, or added in code; they run after the built-ins on frames with their inputs, their
// clouds carry their name, what they throw fails that frame only, and the result does not depend on
// the thread count.
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/generators/generator.hpp"
#include "contactfuse/generators/generator_set.hpp"
#include "contactfuse/io/run_config.hpp"
#include "contactfuse/model/sensor_model.hpp"

namespace contactfuse {
namespace {

const std::string kRobot = CONTACTFUSE_DATA_DIR "/robot";

/// One hypothesis at a link's origin, likelihood from its options; throws on a wrench above `fail_n`.
class OriginGenerator final : public Generator {
 public:
  OriginGenerator(const RobotModel& robot, const GeneratorOptions& options) {
    const auto get = [&](const char* key, const std::string& fallback) {
      const auto it = options.find(key);
      return it == options.end() ? fallback : it->second;
    };
    for (const auto& [key, value] : options)
      if (key != "link" && key != "likelihood" && key != "fail_n") throw InputError("unknown key '" + key + "'");
    link_ = robot.link_index(get("link", "palm_link"));
    if (link_ < 0) throw InputError("no link " + get("link", "palm_link"));
    likelihood_ = std::stod(get("likelihood", "0.5"));
    fail_n_ = std::stod(get("fail_n", "1e9"));
  }
  [[nodiscard]] unsigned inputs() const override { return kWrenchInput; }
  HypothesisCloud generate(const SensorFrame& frame, const GeneratorContext& context) override {
    if (frame.wrench->force_n.norm() > fail_n_) throw std::runtime_error("too much force for this test generator");
    const Eigen::Vector3d p = context.poses.at(static_cast<std::size_t>(link_)).translation();
    HypothesisCloud cloud;
    cloud.source = "ignored: the set names it";
    cloud.push_back(p.x(), p.y(), p.z(), likelihood_);
    return cloud;
  }

 private:
  int link_ = -1;
  double likelihood_ = 0.5, fail_n_ = 1e9;
};

void register_origin_once() {
  static const bool done = [] {
    register_generator("test_origin", [](const RobotModel& robot, const SensorModel&, const GeneratorOptions& options) {
      return std::make_unique<OriginGenerator>(robot, options);
    });
    return true;
  }();
  (void)done;
}

std::string write_config(const std::string& name, const std::string& text) {
  std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path) << text;
  return path;
}

SensorFrame wrench_frame(double t, double fz) {
  SensorFrame frame;
  frame.t_s = t;
  frame.joints_updated = true;
  frame.joints_t_s = t;
  frame.wrench = Wrench{Eigen::Vector3d(0, 0, fz), Eigen::Vector3d::Zero()};
  return frame;
}

TEST(GeneratorRegistry, NamesAreCheckedWhenRegistered) {
  register_origin_once();
  EXPECT_TRUE(generator_registered("test_origin"));
  EXPECT_FALSE(generator_registered("no_such_generator"));
  const auto names = registered_generators();
  EXPECT_NE(std::find(names.begin(), names.end(), "test_origin"), names.end());
  const GeneratorFactory factory = [](const RobotModel&, const SensorModel&, const GeneratorOptions&) {
    return std::unique_ptr<Generator>();
  };
  EXPECT_THROW(register_generator("test_origin", factory), InputError);  // taken
  EXPECT_THROW(register_generator("tactile", factory), InputError);  // a built-in's
  EXPECT_THROW(register_generator("", factory), InputError);
  EXPECT_THROW(register_generator("test_no_factory", GeneratorFactory()), InputError);
}

TEST(GeneratorRegistry, ARunConfigNamesItAndItsOptionsReachIt) {
  register_origin_once();
  const RunConfig config = load_run_config(
      write_config("cf_registry_ok.yml",
                   "generators:\n  test_origin: {enabled: true, replace: true, likelihood: 0.25, link: palm_link}\n"));
  ASSERT_EQ(config.generators.registered.size(), 1u);
  const RegisteredGeneratorConfig& r = config.generators.registered[0];
  EXPECT_EQ(r.name, "test_origin");
  EXPECT_TRUE(r.enabled);
  EXPECT_TRUE(r.replace);
  EXPECT_EQ(r.options, (GeneratorOptions{{"likelihood", "0.25"}, {"link", "palm_link"}}));

  // A section of a generator nobody registered is the misspelt key it always was.
  try {
    (void)load_run_config(write_config("cf_registry_unknown.yml", "generators:\n  test_orign: {enabled: true}\n"));
    FAIL() << "an unregistered generator was accepted";
  } catch (const Error& e) {  // the config reader's error, with file and line
    EXPECT_NE(std::string(e.what()).find("test_orign"), std::string::npos) << e.what();
  }
  EXPECT_THROW(
      (void)load_run_config(write_config("cf_registry_list.yml", "generators:\n  test_origin: {link: [a, b]}\n")),
      Error);

  // Options it refuses, at construction, named with the generator.
  const RobotDescription model = load_robot_description(kRobot);
  GeneratorSetConfig bad;
  bad.registered.push_back({"test_origin", true, false, {{"lnk", "palm_link"}}});
  try {
    GeneratorSet set(model.robot, model.sensors, bad);
    FAIL() << "a bad option was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("generators.test_origin"), std::string::npos) << e.what();
  }
}

TEST(GeneratorRegistry, EnableOnlyTakesBuiltInAndRegisteredNames) {
  register_origin_once();
  GeneratorSetConfig config;
  config.registered.push_back({"test_origin", true, false, {{"likelihood", "0.25"}}});
  enable_only(config, {"force_torque", "tactile"});
  EXPECT_TRUE(config.tactile.enabled && config.force_torque.enabled);
  EXPECT_FALSE(config.range.enabled || config.finger_pose.enabled || config.motion.enabled ||
               config.simulator.enabled || config.null.enabled);
  ASSERT_EQ(config.registered.size(), 1u);
  EXPECT_FALSE(config.registered[0].enabled);  // off: not named
  EXPECT_TRUE(config.force_torque.replace);  // the switches only
  enable_only(config, {"test_origin", "range"});
  EXPECT_TRUE(config.range.enabled && config.registered[0].enabled);
  EXPECT_FALSE(config.tactile.enabled);
  EXPECT_EQ(config.registered[0].options.at("likelihood"), "0.25");  // its section kept
  // A registered generator without a section gets one with no options.
  GeneratorSetConfig bare;
  enable_only(bare, {"test_origin"});
  ASSERT_EQ(bare.registered.size(), 1u);
  EXPECT_EQ(bare.registered[0].name, "test_origin");
  EXPECT_TRUE(bare.registered[0].options.empty());
  // A name that is neither: refused, naming the built-ins, and nothing changed.
  const GeneratorSetConfig before = config;
  try {
    enable_only(config, {"range", "sonar"});
    FAIL() << "an unknown generator was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no generator 'sonar'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tactile, force_torque, range"), std::string::npos) << e.what();
  }
  EXPECT_EQ(config, before);
  EXPECT_EQ(builtin_generators(), (std::vector<std::string>{"tactile", "force_torque", "range", "finger_pose", "motion",
                                                            "simulator", "null"}));
}

TEST(GeneratorRegistry, ItRunsAfterTheBuiltInsOnItsInputsAndFailsAlone) {
  register_origin_once();
  const RobotDescription model = load_robot_description(kRobot);
  GeneratorSetConfig config;
  config.registered.push_back({"test_origin", true, true, {{"likelihood", "0.25"}, {"fail_n", "10"}}});
  GeneratorSet set(model.robot, model.sensors, config);

  const GeneratedClouds out = set.generate(wrench_frame(0.1, -2.0));
  ASSERT_FALSE(out.clouds.empty());
  const HypothesisCloud& last = out.clouds.back();
  EXPECT_EQ(last.source, "test_origin");
  EXPECT_EQ(last.t_s, 0.1);
  EXPECT_TRUE(last.replace);
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(last.likelihood[0], 0.25);
  EXPECT_TRUE(out.failures.empty());
  EXPECT_NE(std::find_if(out.clouds.begin(), out.clouds.end(),
                         [](const HypothesisCloud& c) { return c.source == "force_torque"; }),
            out.clouds.end());

  // Not its input: a frame without a wrench does not run it.
  SensorFrame joints_only = wrench_frame(0.2, 0);
  joints_only.wrench.reset();
  for (const HypothesisCloud& c : set.generate(joints_only).clouds) EXPECT_NE(c.source, "test_origin");

  // What it throws fails it for this frame only; the built-ins deliver.
  const GeneratedClouds failed = set.generate(wrench_frame(0.3, -50.0));
  ASSERT_EQ(failed.failures.size(), 1u);
  EXPECT_EQ(failed.failures[0].generator, "test_origin");
  EXPECT_NE(failed.failures[0].message.find("too much force"), std::string::npos);
  for (const HypothesisCloud& c : failed.clouds) EXPECT_NE(c.source, "test_origin");
  EXPECT_EQ(set.generate(wrench_frame(0.4, -2.0)).clouds.back().source, "test_origin");

  // enabled: false leaves it out.
  config.registered[0].enabled = false;
  GeneratorSet off(model.robot, model.sensors, config);
  for (const HypothesisCloud& c : off.generate(wrench_frame(0.1, -2.0)).clouds) EXPECT_NE(c.source, "test_origin");
}

TEST(GeneratorRegistry, AddedInCodeWithANameOfItsOwnAndTheSameCloudsForOneAndTwoThreads) {
  const RobotDescription model = load_robot_description(kRobot);
  std::vector<GeneratedClouds> results;
  for (const int threads : {1, 2}) {
    GeneratorSetConfig config;
    config.threads = threads;
    GeneratorSet set(model.robot, model.sensors, config);
    set.add_generator("in_code", std::make_unique<OriginGenerator>(model.robot, GeneratorOptions{}));
    EXPECT_THROW(set.add_generator("in_code", std::make_unique<OriginGenerator>(model.robot, GeneratorOptions{})),
                 InputError);
    EXPECT_THROW(set.add_generator("force_torque", std::make_unique<OriginGenerator>(model.robot, GeneratorOptions{})),
                 InputError);
    EXPECT_THROW(set.add_generator("nothing", nullptr), InputError);
    results.push_back(set.generate(wrench_frame(0.1, -3.0)));
  }
  ASSERT_EQ(results[0].clouds.size(), results[1].clouds.size());
  for (std::size_t i = 0; i < results[0].clouds.size(); ++i) {
    EXPECT_EQ(results[0].clouds[i].source, results[1].clouds[i].source);
    EXPECT_EQ(results[0].clouds[i].x_m, results[1].clouds[i].x_m);
    EXPECT_EQ(results[0].clouds[i].likelihood, results[1].clouds[i].likelihood);
  }
  EXPECT_EQ(results[0].clouds.back().source, "in_code");
}

}  // namespace
}  // namespace contactfuse
