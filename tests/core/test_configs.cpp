// Every config struct: validate() refuses a bad value of each field it checks and names that field,
// accepts the defaults and the ends of each documented range, and operator== sees a changed field.
// The constructors call validate(), so a bad config never builds a component.
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "contactfuse/io/run_config.hpp"
#include "contactfuse/model/sensor_model.hpp"

namespace contactfuse {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The message of what validate() throws after `change`, or "(accepted)". A change must also make
/// the config differ from the default under ==, or the test could not tell it was made.
template <class Config>
std::string rejection(const std::function<void(Config&)>& change) {
  Config c;
  change(c);
  EXPECT_FALSE(c == Config{}) << "operator== misses the change";
  try {
    c.validate();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

// Config::member = value must be refused with a message containing `named`.
#define EXPECT_REJECTS(Config, member, value, named)                                             \
  do { /* NOLINTNEXTLINE(bugprone-macro-parentheses): Config is a type, member a field name */   \
    const std::string message_ = rejection<Config>([](Config& c) { c.member = (value); });       \
    EXPECT_NE(message_.find(named), std::string::npos) << #member " = " #value ": " << message_; \
  } while (0)

// Config::member = value is within the documented range.
#define EXPECT_ACCEPTS(Config, member, value)              \
  do {                                                     \
    Config c;                                              \
    c.member = value;                                      \
    EXPECT_NO_THROW(c.validate()) << #member " = " #value; \
  } while (0)

TEST(Configs, TheDefaultsAreValid) {
  EXPECT_NO_THROW(CondensationConfig{}.validate());
  EXPECT_NO_THROW(IntegratorConfig{}.validate());
  EXPECT_NO_THROW(TactileGeneratorConfig{}.validate());
  EXPECT_NO_THROW(ForceTorqueGeneratorConfig{}.validate());
  EXPECT_NO_THROW(RangeGeneratorConfig{}.validate());
  EXPECT_NO_THROW(FingerPoseConfig{}.validate());
  EXPECT_NO_THROW(MotionEstimationConfig{}.validate());
  EXPECT_NO_THROW(SimulatorGeneratorConfig{}.validate());
  EXPECT_NO_THROW(NullBoxConfig{}.validate());
  EXPECT_NO_THROW(GeneratorSetConfig{}.validate());
  EXPECT_NO_THROW(RunConfig{}.validate());
}

TEST(Configs, CondensationAndIntegrator) {
  EXPECT_REJECTS(CondensationConfig, method, static_cast<CondensationMethod>(7),
                 "method must be cluster, centroid or threshold");
  EXPECT_REJECTS(CondensationConfig, threshold, 0.0, "threshold must lie in (0, 1]");
  EXPECT_REJECTS(CondensationConfig, threshold, 1.5, "threshold must lie in (0, 1]");
  EXPECT_REJECTS(CondensationConfig, threshold, kNaN, "threshold");
  EXPECT_ACCEPTS(CondensationConfig, threshold, 1.0);
  EXPECT_REJECTS(IntegratorConfig, voxel_size_m, 0.0, "voxel size must lie in");
  EXPECT_REJECTS(IntegratorConfig, voxel_size_m, kNaN, "voxel size");
  EXPECT_REJECTS(IntegratorConfig, timeout_s, -1.0, "timeout must be");
  EXPECT_REJECTS(IntegratorConfig, timeout_s, kInf, "timeout");
  EXPECT_REJECTS(IntegratorConfig, threads, -1, "threads must lie in [0, 1024]");
  EXPECT_REJECTS(IntegratorConfig, threads, 1025, "threads");
  EXPECT_REJECTS(IntegratorConfig, condensation.threshold, 2.0, "threshold");  // the nested config is checked too
  EXPECT_ACCEPTS(IntegratorConfig, timeout_s, 0.0);
  IntegratorConfig no_voxels;
  no_voxels.voxel_size_m = 0.0;
  EXPECT_THROW(Integrator{no_voxels}, InputError) << "the constructor validates";
}

TEST(Configs, TactileAndForceTorque) {
  EXPECT_REJECTS(TactileGeneratorConfig, source, "", "tactile generator: source must not be empty");
  EXPECT_REJECTS(TactileGeneratorConfig, noise_floor, -0.1, "tactile generator: noise_floor");
  EXPECT_REJECTS(TactileGeneratorConfig, noise_floor, kNaN, "noise_floor");
  EXPECT_ACCEPTS(TactileGeneratorConfig, noise_floor, 0.0);
  using FT = ForceTorqueGeneratorConfig;
  EXPECT_REJECTS(FT, source, "", "force-torque generator: source must not be empty");
  EXPECT_REJECTS(FT, sample_step_m, 1e-7, "sample_step_m must be at least 1e-6 m");
  EXPECT_REJECTS(FT, sample_step_m, kNaN, "sample_step_m");
  EXPECT_REJECTS(FT, surface_tolerance_m, 0.0, "surface_tolerance_m must be > 0");
  EXPECT_REJECTS(FT, force_noise_floor_n, 0.0, "force_noise_floor_n must be > 0");
  EXPECT_REJECTS(FT, force_noise_floor_n, kInf, "force_noise_floor_n");
  EXPECT_REJECTS(FT, box_margin_m, -0.001, "box_margin_m must be >= 0");
  EXPECT_REJECTS(FT, component_floor, 0.0, "component_floor must lie in (0, 1/√3");
  EXPECT_REJECTS(FT, component_floor, 0.6, "component_floor");
  EXPECT_ACCEPTS(FT, component_floor, 1.0 / std::sqrt(3.0));
  EXPECT_ACCEPTS(FT, box_margin_m, 0.0);
  EXPECT_ACCEPTS(FT, sample_step_m, 1e-6);
}

TEST(Configs, Range) {
  using R = RangeGeneratorConfig;
  EXPECT_REJECTS(R, source, "", "range generator: source must not be empty");
  EXPECT_REJECTS(R, ogm_voxel_m, 0.0, "range generator: ogm_voxel_m must be finite and > 0");
  EXPECT_REJECTS(R, surface_tolerance_m, kNaN, "surface_tolerance_m");
  EXPECT_REJECTS(R, max_occlusion_m, kInf, "max_occlusion_m");
  EXPECT_REJECTS(R, motion_translation_m, -0.001, "motion_translation_m");
  EXPECT_REJECTS(R, motion_rotation_rad, kNaN, "motion_rotation_rad");
  EXPECT_REJECTS(R, occupied_threshold, 1.01, "occupied_threshold must lie in [0, 1]");
  EXPECT_REJECTS(R, ogm_ray_step_voxels, 0.005, "ogm_ray_step_voxels must lie in [0.01, 1]");
  EXPECT_REJECTS(R, ogm_ray_step_voxels, 1.5, "ogm_ray_step_voxels");
  // Refused up front: at 1e-7 m the first frame took 38 s and every later one said "initialize() first".
  EXPECT_REJECTS(R, ogm_voxel_m, 1e-7, "ogm_voxel_m must be at least 1e-4 m");
  EXPECT_REJECTS(R, max_occlusion_m, 1000.0, "samples a ray; at most 1e5");
  EXPECT_REJECTS(R, ogm_seen_prior, 1.5, "ogm_seen_prior");
  EXPECT_REJECTS(R, ogm_occluded_prior, -0.5, "ogm_occluded_prior");
  EXPECT_REJECTS(R, sensor_inside, 1.0, "sensor_inside must lie in [0, 1)");
  EXPECT_REJECTS(R, sensor_surface, kNaN, "sensor_surface");
  EXPECT_REJECTS(R, sensor_still, -0.1, "sensor_still");
  EXPECT_REJECTS(R, sensor_still_surface, 1.0, "sensor_still_surface must lie in [0, 1)");
  EXPECT_REJECTS(R, share_lambda_m, -0.001, "share_lambda_m must be finite and >= 0");
  EXPECT_REJECTS(R, share_lambda_m, kInf, "share_lambda_m");
  EXPECT_REJECTS(R, motion_reference, static_cast<MotionReference>(7), "motion_reference must be previous or anchor");
  EXPECT_REJECTS(R, icp_max_iterations, 0, "icp_max_iterations must lie in [1, 10000]");
  EXPECT_REJECTS(R, icp_max_iterations, 10001, "icp_max_iterations");
  EXPECT_REJECTS(R, icp_max_correspondence_m, 0.0, "icp_max_correspondence_m");
  EXPECT_REJECTS(R, icp_transformation_epsilon_m2, -1e-9, "icp_transformation_epsilon_m2");
  EXPECT_REJECTS(R, icp_rotation_epsilon, 1.1, "icp_rotation_epsilon");
  EXPECT_REJECTS(R, icp_fitness_epsilon, kInf, "icp_fitness_epsilon");
  EXPECT_ACCEPTS(R, ogm_ray_step_voxels, 0.01);
  EXPECT_ACCEPTS(R, ogm_ray_step_voxels, 1.0);
  EXPECT_ACCEPTS(R, occupied_threshold, 0.0);
  EXPECT_ACCEPTS(R, occupied_threshold, 1.0);
  EXPECT_ACCEPTS(R, motion_translation_m, 0.0);
  EXPECT_ACCEPTS(R, icp_max_iterations, 10000);
  EXPECT_ACCEPTS(R, icp_rotation_epsilon, 1.0);
}

TEST(Configs, SurfaceGenerators) {
  EXPECT_REJECTS(MotionEstimationConfig, source, "", "motion estimation: source must not be empty");
  EXPECT_REJECTS(MotionEstimationConfig, likelihood, 1.5, "motion estimation: likelihood must lie in [0, 1]");
  EXPECT_REJECTS(MotionEstimationConfig, likelihood, kNaN, "likelihood");
  EXPECT_REJECTS(MotionEstimationConfig, spacing_m, 1e-5, "motion estimation: spacing_m must be at least 1e-4 m");
  EXPECT_REJECTS(MotionEstimationConfig, min_advance_m, -1e-3,
                 "motion estimation: min_advance_m must be finite and >= 0");
  EXPECT_REJECTS(MotionEstimationConfig, min_advance_m, kNaN, "min_advance_m");
  EXPECT_REJECTS(FingerPoseConfig, source, "", "finger pose: source must not be empty");
  EXPECT_REJECTS(FingerPoseConfig, threshold_rad, -0.01, "finger pose: threshold_rad");
  EXPECT_REJECTS(FingerPoseConfig, threshold_rad, kNaN, "threshold_rad");
  EXPECT_REJECTS(FingerPoseConfig, spacing_m, kNaN, "finger pose: spacing_m");
  EXPECT_ACCEPTS(FingerPoseConfig, threshold_rad, 0.0);
  EXPECT_REJECTS(NullBoxConfig, source, "", "null generator: source must not be empty");
  EXPECT_REJECTS(NullBoxConfig, spacing_m, 0.0, "null generator: spacing_m must be at least 1e-4 m");
  EXPECT_ACCEPTS(NullBoxConfig, spacing_m, 1e-4);
  using S = SimulatorGeneratorConfig;
  EXPECT_REJECTS(S, source, "", "simulator generator: source must not be empty");
  EXPECT_REJECTS(S, likelihood, -0.5, "simulator generator: likelihood");
  EXPECT_REJECTS(S, spacing_m, 5e-5, "simulator generator: spacing_m");
  EXPECT_REJECTS(S, contact_tolerance_m, 0.0, "simulator generator: contact_tolerance_m");
  EXPECT_REJECTS(S, pose_noise_m, -0.01, "simulator generator: pose_noise_m must be >= 0");
  EXPECT_REJECTS(S, pose_noise_m, kInf, "pose_noise_m");
  EXPECT_ACCEPTS(S, likelihood, 0.0);
  EXPECT_ACCEPTS(S, likelihood, 1.0);
  EXPECT_REJECTS(S, refine.max_rms_m, 0.0, "pose refinement: max_rms_m must be > 0");
  using P = ObjectPoseRefinementConfig;
  EXPECT_REJECTS(P, start_correspondence_m, kNaN, "pose refinement: start_correspondence_m must be > 0");
  EXPECT_REJECTS(P, final_correspondence_m, 0.1,
                 "pose refinement: final_correspondence_m must lie in (0, start_correspondence_m]");
  EXPECT_REJECTS(P, final_correspondence_m, 0.0, "final_correspondence_m");
  EXPECT_REJECTS(P, max_iterations, 0, "pose refinement: max_iterations must be >= 1");
  EXPECT_REJECTS(P, converged_step_m, -1.0, "pose refinement: converged_step_m");
  EXPECT_REJECTS(P, min_points, 2u, "pose refinement: min_points must be >= 3");
  EXPECT_REJECTS(P, min_inlier_fraction, 1.5, "pose refinement: min_inlier_fraction must lie in (0, 1]");
  EXPECT_REJECTS(P, min_inlier_fraction, 0.0, "min_inlier_fraction");
  EXPECT_REJECTS(P, max_points, 2u, "pose refinement: max_points must be >= 3");
  EXPECT_ACCEPTS(P, final_correspondence_m, 0.06);
}

TEST(Configs, GeneratorSetChecksItsOwnFieldsAndEveryGenerators) {
  using G = GeneratorSetConfig;
  EXPECT_REJECTS(G, threads, -1, "threads must be >= 0");
  EXPECT_REJECTS(G, range.config.source, "", "range generator: source must not be empty");
  EXPECT_REJECTS(G, null.config.source, "tactile", "null and tactile generators both use source 'tactile'");
  EXPECT_REJECTS(G, table_height_m, kNaN, "scene: table_height_m must be finite");
  EXPECT_REJECTS(G, table_half_size_m, 0.0, "scene: table_half_size_m");
  EXPECT_REJECTS(G, null_swept_margin_m, -0.01, "null generator: swept_margin_m must be >= 0");
  EXPECT_REJECTS(G, null_boxes, (std::vector<NullBox>{{{0, 0, 0}, {1, 1, 1}}, {{0, 0, 0}, {1, -1, 1}}}),
                 "null generator: box 1 needs finite min <= max");
  EXPECT_REJECTS(G, null_boxes, (std::vector<NullBox>{{{0, 0, kNaN}, {1, 1, 1}}}), "box 0");
  // One bound on all the boxes together (each under a per-box bound, 200 boxes took 5.4 GB); at the
  // default 5 mm spacing a 0.5 m cube is 1e6 samples, so eleven of them are over 1e7.
  EXPECT_REJECTS(G, null_boxes, (std::vector<NullBox>(11, NullBox{{0, 0, 0}, {0.5, 0.5, 0.5}})),
                 "null generator: the null boxes need 11000000 samples");
  EXPECT_NO_THROW([] {
    G ten;
    ten.null_boxes.assign(10, NullBox{{0, 0, 0}, {0.5, 0.5, 0.5}});
    ten.validate();
  }());
  {
    G table_off;  // without a table its size is not used
    table_off.table = false;
    table_off.table_half_size_m = -1;
    EXPECT_NO_THROW(table_off.validate());
  }
  // Each generator's config, through the set, with the generator's own message.
  EXPECT_REJECTS(G, tactile.config.noise_floor, -1.0, "tactile generator: noise_floor");
  EXPECT_REJECTS(G, force_torque.config.component_floor, 0.0, "force-torque generator: component_floor");
  EXPECT_REJECTS(G, range.config.sensor_surface, 1.0, "range generator: sensor_surface");
  EXPECT_REJECTS(G, finger_pose.config.threshold_rad, -1.0, "finger pose: threshold_rad");
  EXPECT_REJECTS(G, motion.config.likelihood, 2.0, "motion estimation: likelihood");
  EXPECT_REJECTS(G, simulator.config.pose_noise_m, -1.0, "simulator generator: pose_noise_m");
  EXPECT_REJECTS(G, null.config.spacing_m, 1e-9, "null generator: spacing_m must be at least 1e-4 m");
  // A disabled generator's config is checked all the same: enabling it must not uncover an error.
  const std::string why = rejection<G>([](G& c) {
    c.range.enabled = false;
    c.range.config.ogm_voxel_m = -1;
  });
  EXPECT_NE(why.find("range generator: ogm_voxel_m"), std::string::npos) << why;
  EXPECT_REJECTS(RunConfig, integrator.timeout_s, -1.0, "timeout");
  EXPECT_REJECTS(RunConfig, generators.motion.config.spacing_m, 0.0, "motion estimation: spacing_m");
}

TEST(Configs, EqualityComparesEveryField) {
  // Fields that validate() does not check (flags, lists, seeds, paths), and nested ones.
  ForceTorqueGeneratorConfig ft;
  ft.push_only = false;
  EXPECT_FALSE(ft == ForceTorqueGeneratorConfig{});
  ft = {};
  ft.hand_links = {"palm"};
  EXPECT_FALSE(ft == ForceTorqueGeneratorConfig{});
  SimulatorGeneratorConfig sim;
  sim.noise_seed = 2;
  EXPECT_FALSE(sim == SimulatorGeneratorConfig{});
  RangeGeneratorConfig range;
  range.links = {"finger_1_distal"};
  EXPECT_FALSE(range == RangeGeneratorConfig{});
  range = {};
  EXPECT_TRUE(range == RangeGeneratorConfig{}) << "equal again once reset";
  CondensationConfig set_to_default;
  set_to_default.threshold = default_threshold(set_to_default.method);
  EXPECT_FALSE(set_to_default == CondensationConfig{}) << "a threshold set to the default is not an unset one";
  EXPECT_FALSE(NullBox({{0, 0, 0}, {1, 1, 1}}) == NullBox({{0, 0, 0}, {1, 1, 2}}));
  EXPECT_TRUE(NullBox({{0, 0, 0}, {1, 1, 1}}) == NullBox({{0, 0, 0}, {1, 1, 1}}));
  const auto changed = [](const std::function<void(GeneratorSetConfig&)>& f) {
    GeneratorSetConfig g;
    f(g);
    return !(g == GeneratorSetConfig{});
  };
  EXPECT_TRUE(changed([](GeneratorSetConfig& g) { g.tactile.enabled = false; }));
  EXPECT_TRUE(changed([](GeneratorSetConfig& g) { g.null.config.spacing_m = 0.004; }));
  EXPECT_TRUE(changed([](GeneratorSetConfig& g) { g.null_boxes.push_back({{0, 0, 0}, {1, 1, 1}}); }));
  EXPECT_TRUE(changed([](GeneratorSetConfig& g) { g.null_swept = true; }));
  EXPECT_TRUE(changed([](GeneratorSetConfig& g) { g.null_swept_links = {"palm"}; }));
  EXPECT_TRUE(changed([](GeneratorSetConfig& g) { g.simulator_mesh = "box.obj"; }));
  EXPECT_TRUE(changed([](GeneratorSetConfig& g) { g.table = false; }));
  EXPECT_TRUE(changed([](GeneratorSetConfig& g) { g.finger_pose.config.spacing_m = 0.004; }));
  EXPECT_FALSE(changed([](GeneratorSetConfig&) {}));
  RunConfig run;
  run.integrator.condensation.method = CondensationMethod::kCentroid;
  EXPECT_FALSE(run == RunConfig{});
}

TEST(Configs, TheConstructorsValidate) {
  const RobotDescription model = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const RobotModel& robot = model.robot;
  TactileGeneratorConfig tactile;
  tactile.noise_floor = -1;
  EXPECT_THROW(TactileGenerator(robot, model.sensors, tactile), InputError);
  ForceTorqueGeneratorConfig ft;
  ft.component_floor = 1.0;
  EXPECT_THROW(ForceTorqueGenerator(robot, model.sensors, ft), InputError);
  const Scene no_scene;
  RangeGeneratorConfig range;
  range.icp_max_iterations = 0;
  EXPECT_THROW(RangeGenerator(robot, no_scene, range), InputError);
  FingerPoseConfig finger;
  finger.threshold_rad = kNaN;
  EXPECT_THROW(FingerPoseGenerator(robot, model.sensors.compliant_joints, finger), InputError);
  MotionEstimationConfig motion;
  motion.likelihood = 1.5;
  EXPECT_THROW(MotionEstimationGenerator(robot, motion), InputError);
  SimulatorGeneratorConfig sim;
  sim.likelihood = -1;
  EXPECT_THROW(SimulatorGenerator(robot, TriangleMesh::box({0.1, 0.1, 0.1}), sim), InputError);
  NullBoxConfig null;
  null.spacing_m = 0;
  EXPECT_THROW(null_box_cloud({}, 0.0, null), InputError) << "even with no box to sample";
  GeneratorSetConfig set;
  set.range.config.sensor_still = 1.0;
  try {
    GeneratorSet generators(robot, model.sensors, set);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("range generator: sensor_still"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace contactfuse
