#include "contactfuse/io/run_config.hpp"

#include <filesystem>
#include <functional>
#include <initializer_list>
#include <utility>

#include "util/yaml_reader.hpp"

namespace contactfuse {
namespace {

using Reader = YamlReader<ConfigError>;

/// A list of {min: [x, y, z], max: [x, y, z]} boxes (null boxes, the scene's static boxes).
void read_boxes(const Reader& r, const YAML::Node& list, const char* key, const char* what, std::vector<NullBox>& out) {
  if (!list.IsSequence()) r.fail(list, std::string(key) + " must be a list");
  out.clear();
  for (const YAML::Node& b : list) {
    NullBox box;
    r.fields(b, what,
             {{"min", [&](const YAML::Node& v) { box.min_m = r.vec3(v, "min"); }},
              {"max", [&](const YAML::Node& v) { box.max_m = r.vec3(v, "max"); }}});
    if (!b["min"] || !b["max"]) r.fail(b, std::string(what) + " needs min and max");
    out.push_back(box);
  }
}

/// generators.tactile: the tactile generator's section.
void read_tactile(const YAML::Node& n, const Reader& r, GeneratorSetConfig& g) {
  auto& s = g.tactile;
  r.fields(n, "generators.tactile",
           {{"enabled", r.flag(s.enabled)},
            {"replace", r.flag(s.replace)},
            {"source", r.name(s.config.source)},
            {"noise_floor", r.real(s.config.noise_floor)},
            {"drop_isolated_taxels", r.flag(s.config.drop_isolated_taxels)},
            {"estimate_floor", r.flag(s.config.estimate_floor)},
            {"floor_sigmas", r.real(s.config.floor_sigmas)},
            {"floor_min_frames", r.integer(s.config.floor_min_frames)},
            {"floor_window_frames", r.integer(s.config.floor_window_frames)},
            {"tare_max", r.real(s.config.tare_max)}});
}

/// generators.force_torque: the force-torque generator's section.
void read_force_torque(const YAML::Node& n, const Reader& r, GeneratorSetConfig& g) {
  auto& s = g.force_torque;
  r.fields(n, "generators.force_torque",
           {{"enabled", r.flag(s.enabled)},
            {"replace", r.flag(s.replace)},
            {"source", r.name(s.config.source)},
            {"force_noise_floor_n", r.real(s.config.force_noise_floor_n)},
            {"box_margin_m", r.real(s.config.box_margin_m)},
            {"sample_step_m", r.real(s.config.sample_step_m)},
            {"surface_tolerance_m", r.real(s.config.surface_tolerance_m)},
            {"miss_tolerance_m", r.real(s.config.miss_tolerance_m)},
            {"component_floor", r.real(s.config.component_floor)},
            {"push_only", r.flag(s.config.push_only)},
            {"friction_cone_rad", r.real(s.config.friction_cone_rad)},
            {"first_entry_only", r.flag(s.config.first_entry_only)},
            {"entry_gap_m", r.real(s.config.entry_gap_m)},
            {"estimate_bias", r.flag(s.config.bias.enabled)},
            {"bias_min_frames", r.integer(s.config.bias.min_frames)},
            {"bias_window_frames", r.integer(s.config.bias.window_frames)},
            {"bias_gate_n", r.real(s.config.bias.gate_n)},
            {"bias_warmup_gate_n", r.real(s.config.bias.warmup_gate_n)},
            {"average_steady", r.flag(s.config.steady.enabled)},
            {"steady_max_frames", r.integer(s.config.steady.max_frames)},
            {"steady_gate_n", r.real(s.config.steady.gate_n)},
            {"steady_gate_m", r.real(s.config.steady.gate_m)},
            {"hand_links", r.names(s.config.hand_links)}});
}

/// generators.range: the range generator's section.
void read_range(const YAML::Node& n, const Reader& r, GeneratorSetConfig& g) {
  auto& s = g.range;
  r.fields(n, "generators.range",
           {{"enabled", r.flag(s.enabled)},
            {"replace", r.flag(s.replace)},
            {"source", r.name(s.config.source)},
            {"ogm_voxel_m", r.real(s.config.ogm_voxel_m)},
            {"surface_tolerance_m", r.real(s.config.surface_tolerance_m)},
            {"motion_translation_m", r.real(s.config.motion_translation_m)},
            {"motion_rotation_rad", r.real(s.config.motion_rotation_rad)},
            {"robot_motion_window_s", r.real(s.config.robot_motion_window_s)},
            {"robot_motion_min_m", r.real(s.config.robot_motion_min_m)},
            {"table_clearance_m", r.real(s.config.table_clearance_m)},
            {"occupied_threshold", r.real(s.config.occupied_threshold)},
            {"max_occlusion_m", r.real(s.config.max_occlusion_m)},
            {"ogm_ray_step_voxels", r.real(s.config.ogm_ray_step_voxels)},
            {"ogm_one_ray_per_voxel", r.flag(s.config.ogm_one_ray_per_voxel)},
            {"ogm_max_voxels", [&s](const YAML::Node& v) { s.config.ogm_max_voxels = v.as<std::size_t>(); }},
            {"ogm_seen_prior", r.real(s.config.ogm_seen_prior)},
            {"ogm_occluded_prior", r.real(s.config.ogm_occluded_prior)},
            {"sensor_inside", r.real(s.config.sensor_inside)},
            {"sensor_surface", r.real(s.config.sensor_surface)},
            {"sensor_still", r.real(s.config.sensor_still)},
            {"sensor_still_surface", r.real(s.config.sensor_still_surface)},
            {"hold_contact", r.flag(s.config.hold_contact)},
            {"motion_reference",
             [&](const YAML::Node& v) {
               if (!parse_motion_reference(v.as<std::string>(), s.config.motion_reference))
                 r.fail(v, "generators.range.motion_reference must be previous or anchor");
             }},
            {"ogm_follows_object", r.flag(s.config.ogm_follows_object)},
            {"share_lambda_m", r.real(s.config.share_lambda_m)},
            {"cloud_cluster_gap_m", r.real(s.config.cloud_cluster_gap_m)},
            {"icp_max_iterations", r.integer(s.config.icp_max_iterations)},
            {"icp_max_correspondence_m", r.real(s.config.icp_max_correspondence_m)},
            {"icp_transformation_epsilon_m2", r.real(s.config.icp_transformation_epsilon_m2)},
            {"icp_rotation_epsilon", r.real(s.config.icp_rotation_epsilon)},
            {"icp_fitness_epsilon", r.real(s.config.icp_fitness_epsilon)},
            {"links", r.names(s.config.links)}});
}

/// generators.finger_pose: the finger-pose generator's section.
void read_finger_pose(const YAML::Node& n, const Reader& r, GeneratorSetConfig& g) {
  auto& s = g.finger_pose;
  r.fields(n, "generators.finger_pose",
           {{"enabled", r.flag(s.enabled)},
            {"replace", r.flag(s.replace)},
            {"source", r.name(s.config.source)},
            {"threshold_rad", r.real(s.config.threshold_rad)},
            {"spacing_m", r.real(s.config.spacing_m)}});
}

/// generators.motion: the motion generator's section.
void read_motion(const YAML::Node& n, const Reader& r, GeneratorSetConfig& g) {
  auto& s = g.motion;
  r.fields(n, "generators.motion",
           {{"enabled", r.flag(s.enabled)},
            {"replace", r.flag(s.replace)},
            {"source", r.name(s.config.source)},
            {"likelihood", r.real(s.config.likelihood)},
            {"spacing_m", r.real(s.config.spacing_m)},
            {"links", r.names(s.config.links)},
            {"leading_only", r.flag(s.config.leading_only)},
            {"min_advance_m", r.real(s.config.min_advance_m)},
            {"held_joints", r.names(s.config.held_joints)}});
}

/// generators.simulator: the simulator generator's section.
void read_simulator(const YAML::Node& n, const Reader& r, GeneratorSetConfig& g) {
  auto& s = g.simulator;
  r.fields(n, "generators.simulator",
           {{"enabled", r.flag(s.enabled)},
            {"replace", r.flag(s.replace)},
            {"source", r.name(s.config.source)},
            {"likelihood", r.real(s.config.likelihood)},
            {"contact_tolerance_m", r.real(s.config.contact_tolerance_m)},
            {"spacing_m", r.real(s.config.spacing_m)},
            {"pose_noise_m", r.real(s.config.pose_noise_m)},
            {"noise_seed", [&](const YAML::Node& v) { s.config.noise_seed = v.as<std::uint64_t>(); }},
            {"links", r.names(s.config.links)},
            {"mesh", r.path(g.simulator_mesh)},
            {"refine", [&](const YAML::Node& v) {
               ObjectPoseRefinementConfig& f = s.config.refine;
               r.fields(v, "generators.simulator.refine",
                        {{"enabled", r.flag(f.enabled)},
                         {"start_correspondence_m", r.real(f.start_correspondence_m)},
                         {"final_correspondence_m", r.real(f.final_correspondence_m)},
                         {"max_iterations", [&](const YAML::Node& k) { f.max_iterations = k.as<int>(); }},
                         {"converged_step_m", r.real(f.converged_step_m)},
                         {"min_points", [&](const YAML::Node& k) { f.min_points = k.as<std::size_t>(); }},
                         {"min_inlier_fraction", r.real(f.min_inlier_fraction)},
                         {"max_rms_m", r.real(f.max_rms_m)},
                         {"max_points", [&](const YAML::Node& k) { f.max_points = k.as<std::size_t>(); }}});
             }}});
}

/// generators.null: the null generator's section.
void read_null(const YAML::Node& n, const Reader& r, GeneratorSetConfig& g) {
  auto& s = g.null;
  r.fields(n, "generators.null",
           {{"enabled", r.flag(s.enabled)},
            {"replace", r.flag(s.replace)},
            {"source", r.name(s.config.source)},
            {"spacing_m", r.real(s.config.spacing_m)},
            {"swept", r.flag(g.null_swept)},
            {"swept_margin_m", r.real(g.null_swept_margin_m)},
            {"swept_links", r.names(g.null_swept_links)},
            {"boxes", [&](const YAML::Node& list) {
               read_boxes(r, list, "generators.null.boxes", "a null box", g.null_boxes);
             }}});
}

/// generators.NAME of a generator of the registry (generators/generator.hpp): enabled, replace, and
/// its own keys as strings. False when no generator of that name is registered.
bool read_registered(const std::string& key, const YAML::Node& n, const Reader& r, GeneratorSetConfig& g) {
  if (!generator_registered(key)) return false;
  const std::string what = "generators." + key;
  RegisteredGeneratorConfig config;
  config.name = key;
  if (!n.IsMap()) r.fail(n, what + " must be a map of keys");
  r.no_repeated_keys(n, what);
  for (const auto& item : n) {
    const std::string field = r.as<std::string>(item.first, what + " key");
    if (field == "enabled") {
      r.flag(config.enabled)(item.second);
    } else if (field == "replace") {
      r.flag(config.replace)(item.second);
    } else {
      if (!item.second.IsScalar()) r.fail(item.second, what + "." + field + " must be a number, a word or true/false");
      config.options[field] = item.second.Scalar();
    }
  }
  for (RegisteredGeneratorConfig& existing : g.registered)
    if (existing.name == key) r.fail(n, what + " is given twice");
  g.registered.push_back(std::move(config));
  return true;
}

void read_generators(const YAML::Node& node, const Reader& r, GeneratorSetConfig& g) {
  r.fields(node, "generators",
           {
               {"tactile", [&](const YAML::Node& n) { read_tactile(n, r, g); }},
               {"force_torque", [&](const YAML::Node& n) { read_force_torque(n, r, g); }},
               {"range", [&](const YAML::Node& n) { read_range(n, r, g); }},
               {"finger_pose", [&](const YAML::Node& n) { read_finger_pose(n, r, g); }},
               {"motion", [&](const YAML::Node& n) { read_motion(n, r, g); }},
               {"simulator", [&](const YAML::Node& n) { read_simulator(n, r, g); }},
               {"null", [&](const YAML::Node& n) { read_null(n, r, g); }},
               {"joints_hold_s", r.real(g.joints_hold_s)},
           },
           [&](const std::string& key, const YAML::Node& n) { return read_registered(key, n, r, g); });
}

}  // namespace

void RunConfig::validate() const {
  integrator.validate();
  generators.validate();
}

RunConfig load_run_config(const std::string& path) {
  const Reader r(path, "config file");
  const YAML::Node& root = r.root();
  RunConfig c;
  if (root.IsNull()) return c;  // an empty file: every default
  r.guarded([&] {
    r.fields(root, "the config",
             {
                 {"threads", [&](const YAML::Node& n) { c.generators.threads = c.integrator.threads = n.as<int>(); }},
                 {"integrator",
                  [&](const YAML::Node& n) {
                    r.fields(
                        n, "integrator",
                        {
                            {"voxel_size_m", r.real(c.integrator.voxel_size_m)},
                            {"timeout_s", r.real(c.integrator.timeout_s)},
                            {"method",
                             [&](const YAML::Node& v) {
                               if (!parse_condensation_method(v.as<std::string>(), c.integrator.condensation.method))
                                 r.fail(v, "integrator.method must be cluster, centroid or threshold");
                             }},
                            {"threshold",
                             [&](const YAML::Node& v) { c.integrator.condensation.threshold = v.as<double>(); }},
                            {"merge_radius_m", r.real(c.integrator.condensation.merge_radius_m)},
                            {"tracking",
                             [&](const YAML::Node& v) {
                               TrackingConfig& t = c.integrator.tracking;
                               r.fields(v, "integrator.tracking",
                                        {{"enabled", r.flag(t.enabled)},
                                         {"track_radius_m", r.real(t.track_radius_m)},
                                         {"end_after_frames", r.integer(t.end_after_frames)},
                                         {"move_threshold_m", r.real(t.move_threshold_m)}});
                             }},
                            {"max_cloud_points", r.count(c.integrator.limits.max_cloud_points)},
                            {"max_voxels", r.count(c.integrator.limits.max_voxels)},
                            {"max_contacts", r.count(c.integrator.condensation.max_contacts)},
                        });
                  }},
                 {"scene",
                  [&](const YAML::Node& n) {
                    r.fields(n, "scene",
                             {{"table", r.flag(c.generators.table)},
                              {"table_height_m", r.real(c.generators.table_height_m)},
                              {"table_half_size_m", r.real(c.generators.table_half_size_m)},
                              {"boxes", [&](const YAML::Node& list) {
                                 read_boxes(r, list, "scene.boxes", "a scene box", c.generators.scene_boxes);
                               }}});
                  }},
                 {"generators", [&](const YAML::Node& n) { read_generators(n, r, c.generators); }},
             });
  });
  return c;
}

}  // namespace contactfuse
