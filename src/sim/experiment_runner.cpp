#include "contactfuse/sim/experiment_runner.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "contactfuse/export/space_export.hpp"
#include "contactfuse/sim/depth_camera_model.hpp"
#include "contactfuse/sim/force_torque_model.hpp"
#include "contactfuse/sim/resting_pose.hpp"
#include "contactfuse/sim/sensor_models.hpp"
#include "contactfuse/sim/sphere_mesh.hpp"
#include "contactfuse/sim/tactile_model.hpp"
#include "contactfuse/streams/generate_stream.hpp"
#include "util/text_format.hpp"

namespace contactfuse {
namespace {

std::string vec(const Eigen::Vector3d& v) {
  std::string out;
  append_triple(out, v.x(), v.y(), v.z(), ", ");
  return out;
}

/// An object's mesh in its resting pose (sim/resting_pose.hpp): `mesh` = rest · the file's vertices.
struct PlacedObject {
  TriangleMesh mesh;
  Eigen::Isometry3d rest = Eigen::Isometry3d::Identity();
};

/// The run's calibration offset of each joint (ModelErrorConfig::joint_offset_rad): one draw per joint
/// and run, added to every reading of it.
JointValues joint_offsets_of_run(const JointValues& joints, const ExperimentConfig& config) {
  JointValues offset;
  for (const auto& [name, value] : joints)
    offset[name] = NoiseStream(config.seed, "run/joint_offset/" + name).gaussian(config.errors.joint_offset_rad);
  return offset;
}

/// The run's camera extrinsic error: believed camera pose = true · this (one draw per run).
Eigen::Isometry3d camera_error_of_run(const ExperimentConfig& config) {
  NoiseStream extrinsic(config.seed, "run/camera_extrinsic");
  Eigen::Isometry3d camera_error = Eigen::Isometry3d::Identity();
  const double tx = extrinsic.gaussian(config.errors.camera_translation_m),
               ty = extrinsic.gaussian(config.errors.camera_translation_m),
               tz = extrinsic.gaussian(config.errors.camera_translation_m);
  // Named draws: the order of a constructor's arguments is unspecified (z first: the order GCC took,
  // which the published tables were made with).
  const double rz = extrinsic.gaussian(config.errors.camera_rotation_rad),
               ry = extrinsic.gaussian(config.errors.camera_rotation_rad),
               rx = extrinsic.gaussian(config.errors.camera_rotation_rad);
  const Eigen::Vector3d rotation(rx, ry, rz);
  camera_error.translation() = Eigen::Vector3d(tx, ty, tz);
  if (rotation.norm() > 0)
    camera_error.linear() = Eigen::AngleAxisd(rotation.norm(), rotation.normalized()).toRotationMatrix();
  return camera_error;
}

/// The hand's inertial load on the F/T sensor per frame (ModelErrorConfig::hand_inertia): −m·a of its
/// centre of mass, a by central differences of the planned frames (0 at the ends), in the sensor frame.
std::vector<Wrench> hand_inertial_load(const RobotDescription& model, const SimulatedTouch& touch) {
  const std::size_t frames = touch.frames.size();
  std::vector<Wrench> inertia(frames);
  if (frames < 3) return inertia;
  const ForceTorqueModelConfig load;
  std::vector<Eigen::Isometry3d> sensor_pose(frames);  // forward kinematics once per frame
  for (std::size_t k = 0; k < frames; ++k)
    sensor_pose[k] = model.robot.forward_kinematics(touch.frames[k].joints)
                         .at(static_cast<std::size_t>(model.sensors.force_torque_link));
  const double dt = touch.frames[1].t_s - touch.frames[0].t_s;
  for (std::size_t k = 1; k + 1 < frames; ++k) {
    const Eigen::Vector3d a = (sensor_pose[k + 1] * load.hand_com_m - 2 * (sensor_pose[k] * load.hand_com_m) +
                               sensor_pose[k - 1] * load.hand_com_m) /
                              (dt * dt);
    inertia[k].force_n = sensor_pose[k].linear().transpose() * (-load.hand_mass_kg * a);
    inertia[k].torque_nm = load.hand_com_m.cross(inertia[k].force_n);
  }
  return inertia;
}

/// A sensor log's records (docs/sensor_log.md), appended to `log` at time `t` (as written).
void append_joints_record(std::string& log, const std::string& t, const JointValues& read) {
  log += "{\"t\": " + t + ", \"type\": \"joints\", \"positions\": {";
  bool first = true;
  for (const auto& [name, value] : read)
    log += (first ? "\"" : ", \"") + name + "\": " + format_number(value), first = false;
  log += "}}\n";
}

void append_tactile_record(std::string& log, const std::string& t, const TactilePad& pad, const TactileReading& r) {
  log += "{\"t\": " + t + ", \"type\": \"tactile\", \"pad\": " + json_quoted(pad.id) +
         ", \"rows\": " + std::to_string(pad.rows) + ", \"cols\": " + std::to_string(pad.cols) + ", \"values\": [";
  for (std::size_t v = 0; v < r.values.size(); ++v) log += (v ? ", " : "") + format_number(r.values[v]);
  log += "]}\n";
}

void append_wrench_record(std::string& log, const std::string& t, const Wrench& w) {
  log += "{\"t\": " + t + ", \"type\": \"wrench\", \"wrench\": [" + format_number(w.force_n.x()) + ", " +
         format_number(w.force_n.y()) + ", " + format_number(w.force_n.z()) + ", " + format_number(w.torque_nm.x()) +
         ", " + format_number(w.torque_nm.y()) + ", " + format_number(w.torque_nm.z()) + "]}\n";
}

void append_points_record(std::string& log, const std::string& t, const PointCloudSoA& points) {
  log += "{\"t\": " + t + ", \"type\": \"points\", \"frame\": \"root\", \"points\": [";
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0) log += ", ";
    append_triple(log, points.x[i], points.y[i], points.z[i], ", ");
  }
  log += "]}\n";
}

/// What a depth camera view needs besides the frame: the camera, its noise model and extrinsic error,
/// the object's mesh (in its resting pose) and that mesh's bounding box.
struct CameraShot {
  const DepthCamera& camera;
  const DepthCameraModelConfig& config;
  const Eigen::Isometry3d& extrinsic_error;
  const std::string& object_name;
  const TriangleMesh& mesh;
  const Eigen::AlignedBox3d& mesh_box;
};

/// The segmented object points of the scene of `seen` (object, table and the real robot's spheres,
/// which occlude), ray cast, mapped to root through the camera pose the robot believes, and segmented
/// at the joints it read then (`read`), geometry only, around the perceived object position.
PointCloudSoA camera_points(const CameraShot& shot, const RobotModel& robot, const RobotModel& true_robot,
                            const TouchFrame& seen, const JointValues& read, const Eigen::Vector3d& perceived_object_m,
                            NoiseStream& noise) {
  const LinkPoses seen_poses = robot.forward_kinematics(seen.joints);
  const Eigen::Isometry3d camera_pose = seen_poses.at(static_cast<std::size_t>(shot.camera.link)) * shot.camera.pose;
  Scene scene;
  scene.add_mesh(shot.object_name, shot.mesh, seen.object_pose);
  scene.add_table_plane(0.0, 3.0);
  SphereCloud robot_spheres;
  true_robot.spheres_in_root(seen_poses, {}, robot_spheres);  // the real surface occludes
  add_sphere_meshes(scene, "robot", robot_spheres);
  scene.commit();
  Eigen::AlignedBox3d box;
  for (int corner = 0; corner < 8; ++corner)
    box.extend(seen.object_pose * shot.mesh_box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)));
  PointCloudSoA cloud = render_depth(scene, shot.camera, camera_pose, shot.config, noise,
                                     box_window(shot.camera, camera_pose, box, 0.05));
  const Eigen::Isometry3d believed_from_true = camera_pose * shot.extrinsic_error * camera_pose.inverse();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = believed_from_true * Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]);
    cloud.x[i] = p.x(), cloud.y[i] = p.y(), cloud.z[i] = p.z();
  }
  SphereCloud logged_spheres;
  robot.spheres_in_root(robot.forward_kinematics(read), {}, logged_spheres);  // the model, at the cloud's time
  return segment_object(cloud, logged_spheres, perceived_object_m);
}

/// One touch's sensor log (docs/sensor_log.md): hand flags, then per frame the joint readings, the
/// wrench and the perceived object pose (the pose of the mesh file's frame: the touch's pose · rest).
ExperimentTouchLog write_log(const RobotDescription& model, const RobotModel& true_robot,
                             const ExperimentObject& object, const PlacedObject& placed, const SimulatedTouch& touch,
                             const ExperimentConfig& config) {
  const TriangleMesh& mesh = placed.mesh;
  ExperimentTouchLog out;
  out.object = object.name, out.touch = touch.index;
  const RobotModel& robot = model.robot;
  EncoderModelConfig encoders;
  encoders.noise_scale = config.noise_scale;
  const EncoderModel encoder(encoders, config.seed, stream_key(object.name, touch.index, "encoders"));
  const JointValues joint_offset = joint_offsets_of_run(touch.frames.front().joints, config);
  const Eigen::Isometry3d camera_error = camera_error_of_run(config);
  NoiseStream encoder_noise(config.seed, stream_key(object.name, touch.index, "encoder_readings"));
  NoiseStream pose_noise(config.seed, stream_key(object.name, touch.index, "perceived_pose"));
  const double sigma_m = config.pose_error_m * config.noise_scale;
  const double ez = pose_noise.gaussian(sigma_m), ey = pose_noise.gaussian(sigma_m),
               ex = pose_noise.gaussian(sigma_m);  // named, z first: as camera_error_of_run
  const Eigen::Vector3d pose_error(ex, ey, ez);
  std::optional<ForceTorqueModel> ft;
  if (model.sensors.force_torque_link >= 0) {
    ForceTorqueModelConfig c;
    c.noise_scale = config.noise_scale;
    ft.emplace(robot, model.sensors.force_torque_link, c, config.seed);
    ft->start_touch(NoiseStream(config.seed, stream_key(object.name, touch.index, "force_torque")),
                    robot.forward_kinematics(touch.frames.front().joints));  // tared before the approach
  }
  // The pads' dead taxels and baselines belong to the hardware: the same in every touch of the run.
  std::vector<TactileModel> pads;
  std::vector<NoiseStream> pad_noise;
  for (const TactilePad& pad : model.sensors.pads) {
    TactileModelConfig c;
    c.noise_scale = config.noise_scale;
    pads.emplace_back(pad, c, config.seed, "tactile");
    pad_noise.emplace_back(config.seed, stream_key(object.name, touch.index, "tactile/" + pad.id));
  }
  DepthCameraModelConfig camera_config;
  camera_config.noise_scale = config.noise_scale;
  NoiseStream camera_noise(config.seed, stream_key(object.name, touch.index, "depth_camera"));
  Eigen::AlignedBox3d mesh_box;
  for (const Eigen::Vector3d& v : mesh.vertices) mesh_box.extend(v);
  const std::size_t frames = touch.frames.size();
  std::vector<Wrench> inertia(frames);
  if (ft && config.errors.hand_inertia) inertia = hand_inertial_load(model, touch);
  // The camera's latency in whole frames: frame k's cloud shows frame k − lag.
  std::size_t lag = 0;
  if (frames >= 2)
    lag = static_cast<std::size_t>(
        std::lround(config.errors.camera_latency_s / (touch.frames[1].t_s - touch.frames[0].t_s)));
  std::vector<JointValues> readings;  // per frame, for the camera's segmentation at the cloud's own time
  std::string& log = out.log;
  log = "{\"t\": 0, \"type\": \"hand\", \"commanded\": false, \"actuated\": false}\n";
  for (std::size_t k_frame = 0; k_frame < frames; ++k_frame) {
    const TouchFrame& frame = touch.frames[k_frame];
    const std::string t = format_number(frame.t_s);
    JointValues read = encoder.measure(frame.joints, encoder_noise);
    for (auto& [name, value] : read) value += joint_offset.count(name) ? joint_offset.at(name) : 0.0;
    readings.push_back(read);
    append_joints_record(log, t, read);
    std::vector<ContactForce> forces;
    for (std::size_t i = 0; i < frame.contacts.size(); ++i)
      forces.push_back({frame.contacts[i], frame.forces_on_robot_n[i]});
    const LinkPoses poses = robot.forward_kinematics(frame.joints);
    for (std::size_t p = 0; p < pads.size(); ++p) {
      const TactilePad& pad = model.sensors.pads[p];
      append_tactile_record(log, t, pad, pads[p].measure(forces, poses, pad_noise[p]));
    }
    if (ft) {
      Wrench w = ft->measure(forces, poses);
      w.force_n += inertia[k_frame].force_n, w.torque_nm += inertia[k_frame].torque_nm;
      append_wrench_record(log, t, w);
    }
    if (model.sensors.camera) {
      const std::size_t shown = k_frame >= lag ? k_frame - lag : 0;  // camera latency: an older scene
      const CameraShot shot{*model.sensors.camera, camera_config, camera_error, object.name, mesh, mesh_box};
      const PointCloudSoA seen = camera_points(shot, robot, true_robot, touch.frames[shown], readings[shown],
                                               frame.object_pose.translation() + pose_error, camera_noise);
      append_points_record(log, t, seen);
    }
    const Eigen::Isometry3d file_pose = frame.object_pose * placed.rest;
    const Eigen::Quaterniond r(file_pose.linear());
    log += "{\"t\": " + t + ", \"type\": \"object_pose\", \"mesh\": " + json_quoted(object.mesh_path) +
           ", \"position\": " + vec(file_pose.translation() + pose_error) + ", \"orientation\": [" +
           format_number(r.x()) + ", " + format_number(r.y()) + ", " + format_number(r.z()) + ", " +
           format_number(r.w()) + "]}\n";
    FrameTruth truth;
    truth.t_s = frame.t_s;
    for (std::size_t i = 0; i < frame.contacts.size(); ++i)
      truth.contacts.push_back({static_cast<int>(i), frame.contacts[i].position_m, frame.forces_on_robot_n[i].norm()});
    out.truth.push_back(std::move(truth));
  }
  return out;
}

/// The robot as it really is (ModelErrorConfig::sphere_model_m): the model's spheres, each centre and
/// radius off by one draw per run; the model itself when the error is 0.
RobotModel true_robot_of(const RobotModel& model, const ExperimentConfig& config) {
  RobotModel robot = model;
  const double sigma = config.errors.sphere_model_m;
  if (sigma <= 0) return robot;
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    NoiseStream noise(config.seed, "run/sphere_model/" + robot.links()[l].name);
    std::vector<LinkSphere> spheres = robot.spheres(static_cast<int>(l));
    if (spheres.empty()) continue;
    for (LinkSphere& s : spheres) {
      const double dz = noise.gaussian(sigma), dy = noise.gaussian(sigma), dx = noise.gaussian(sigma);  // z first
      s.center_m += Eigen::Vector3d(dx, dy, dz);
      s.radius_m = std::max(0.5 * s.radius_m, s.radius_m + noise.gaussian(sigma));
    }
    robot.set_spheres(static_cast<int>(l), std::move(spheres));
  }
  return robot;
}

/// The frames `run` writes (docs/formats.md), read back.
std::vector<Frame> parse_frames(const std::string& text) {
  std::vector<Frame> frames;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line);
    Frame f;
    f.t_s = j.at("t").get<double>();
    for (const auto& c : j.at("contacts")) {
      Contact k;
      const auto& p = c.at("position");
      k.position_m = {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
      k.sigma_m = c.at("sigma").get<double>();
      k.mass = c.at("mass").get<double>();
      k.likelihood = c.at("likelihood").get<double>();
      if (c.contains("id")) k.id = c.at("id").get<std::int64_t>();
      f.contacts.push_back(std::move(k));
    }
    if (j.contains("events"))  // the latency measure reads the started events
      for (const auto& e : j.at("events")) {
        ContactEvent event;
        const std::string type = e.at("event").get<std::string>();
        event.event = type == "started" ? ContactEventType::kStarted
                      : type == "moved" ? ContactEventType::kMoved
                                        : ContactEventType::kEnded;
        event.id = e.at("id").get<std::int64_t>();
        const auto& p = e.at("position");
        event.position_m = {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
        f.events.push_back(std::move(event));
      }
    frames.push_back(std::move(f));
  }
  return frames;
}

RunConfig with_only(RunConfig run, const std::vector<std::string>& generators) {
  try {
    enable_only(run.generators, generators);
  } catch (const InputError& e) {
    throw InputError(std::string("experiment: ") + e.what());
  }
  run.generators.threads = run.integrator.threads = 1;  // touches are the parallel unit
  run.integrator.tracking.enabled = true;  // false contacts are counted per track
  return run;
}

}  // namespace

void use_seed_method(GeneratorSetConfig& g) {
  g.force_torque.replace = g.range.replace = false;  // every cloud stays until it expires
  g.force_torque.config.push_only = false;  // both halves of the line of action (§4.4.3), no friction cone
  g.force_torque.config.first_entry_only = false;
  g.force_torque.config.bias.enabled = false;  // the reading taken as the contacts' wrench
  g.force_torque.config.steady.enabled = false;  // each reading on its own
  g.force_torque.config.miss_tolerance_m = 0.0;  // a line that misses the hand makes nothing
  RangeGeneratorConfig& r = g.range.config;  // §4.4.4 as written, at the first implementation's T_max
  r.motion_reference = MotionReference::kPrevious;
  r.ogm_follows_object = false;
  r.sensor_still_surface = 0.0;
  r.share_lambda_m = 0.0;
  r.cloud_cluster_gap_m = 0.0;  // every point of the cloud
  r.motion_translation_m = 0.005;
  r.hold_contact = false;  // hypotheses only on frames of motion
  r.robot_motion_window_s = 0.0;  // any motion ICP sees
  r.table_clearance_m = 0.0;
  g.tactile.config.drop_isolated_taxels = false;  // every taxel over the fixed floor
  g.tactile.config.estimate_floor = false;
  g.motion.config.leading_only = false;  // the whole predicted surface (§4.5.1)
  g.motion.replace = false;
  g.simulator.config.refine.enabled = false;  // the perceived pose as given (§4.7.1)
}

std::vector<ExperimentConfiguration> seed_configurations() {
  return {{"Tactile", {"tactile"}},
          {"Force", {"force_torque"}},
          {"Range", {"range"}},
          {"All", {"tactile", "force_torque", "range"}},
          {"All+Simulator", {"tactile", "force_torque", "range", "simulator"}},
          {"All+Motion", {"tactile", "force_torque", "range", "motion"}},
          {"Force (seed)", {"force_torque"}, true},
          {"Range (seed)", {"range"}, true},
          {"All+Simulator (seed)", {"tactile", "force_torque", "range", "simulator"}, true}};
}

void ModelErrorConfig::validate() const {
  for (const auto& [name, v] : {std::pair{"joint_offset_rad", joint_offset_rad},
                                {"camera_translation_m", camera_translation_m},
                                {"camera_rotation_rad", camera_rotation_rad},
                                {"sphere_model_m", sphere_model_m},
                                {"camera_latency_s", camera_latency_s}})
    if (!(std::isfinite(v) && v >= 0 && v <= 1))
      throw InputError(std::string("experiment: ") + name + " must lie in [0, 1]");
}

void ExperimentConfig::validate() const {
  if (touches_per_object < 1 || touches_per_object > 1000)
    throw InputError("experiment: touches must lie in [1, 1000]");
  if (!(std::isfinite(noise_scale) && noise_scale >= 0))
    throw InputError("experiment: noise scale must be finite and >= 0");
  if (!(std::isfinite(pose_error_m) && pose_error_m >= 0 && pose_error_m <= 1))
    throw InputError("experiment: pose error must lie in [0, 1] m");
  if (threads < 0 || threads > 1024) throw InputError("experiment: threads must lie in [0, 1024]");
  if (configurations.empty()) throw InputError("experiment: no configuration to evaluate");
  plan.validate();
  errors.validate();
  metrics.validate();
  run.validate();
  for (const ExperimentConfiguration& c : configurations) (void)with_only(run, c.generators);
}

ExperimentResult run_experiment(const RobotDescription& model, const std::vector<ExperimentObject>& objects,
                                const ExperimentConfig& config, const ExperimentProgress& progress) {
  config.validate();
  // Plan every touch first (serially per object: the plan is cheap next to the runs).
  std::vector<std::pair<const ExperimentObject*, SimulatedTouch>> touches;
  // Each mesh is put in its resting pose first: the planner takes it on z = 0, centre of mass at the origin.
  std::vector<PlacedObject> placed;
  placed.reserve(objects.size());
  std::vector<const PlacedObject*> mesh_of;
  ExperimentResult result;
  const RobotModel true_robot = true_robot_of(model.robot, config);
  for (const ExperimentObject& object : objects) {
    PlacedObject p;
    p.mesh = TriangleMesh::load(object.mesh_path);
    RestingPose rest = resting_pose(p.mesh, object.mesh_path, config.resting_rule);
    p.rest = rest.pose;
    for (Eigen::Vector3d& v : p.mesh.vertices) v = p.rest * v;
    if (!rest.note.empty()) result.notes.push_back(object.name + ": " + rest.note);
    result.resting_poses.push_back(std::move(rest));
    placed.push_back(std::move(p));
    const PlacedObject& here = placed.back();
    TouchPlanConfig plan = config.plan;
    plan.seed = config.seed;
    for (SimulatedTouch& t :
         plan_touches(true_robot, model.sensors, object.name, here.mesh, config.touches_per_object, plan))
      touches.emplace_back(&object, std::move(t)), mesh_of.push_back(&here);
  }
  const std::size_t n = touches.size(), rows = config.configurations.size();
  std::vector<ExperimentTouchLog> logs(n);
  std::vector<TouchScore> scores(n * rows);
  std::vector<std::size_t> failures(n, 0);
  std::vector<std::vector<std::string>> messages(n);
  std::atomic<std::size_t> done{0};
  tbb::task_arena arena(config.threads == 0 ? tbb::task_arena::automatic : config.threads);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
      const auto& [object, touch] = touches[i];
      logs[i] = write_log(model, true_robot, *object, *mesh_of[i], touch, config);
      for (std::size_t r = 0; r < rows; ++r) {
        const ExperimentConfiguration& row = config.configurations[r];
        RunConfig run = with_only(config.run, row.generators);
        if (row.seed_method) use_seed_method(run.generators);
        GeneratorSet generators(model.robot, model.sensors, run.generators);
        Integrator integrator(run.integrator);
        GenerateStreamOptions options;
        options.detach_after_s = run.integrator.timeout_s;
        std::istringstream in(logs[i].log);
        std::ostringstream out, err;
        const GenerateStats stats =
            generate_stream(in, object->name, out, err, model.sensors, generators, &integrator, options);
        failures[i] += stats.failures + stats.rejected;
        if (stats.failures + stats.rejected > 0) {
          std::istringstream lines(err.str());
          for (std::string line; std::getline(lines, line);)
            if (!line.empty() && line.find(": warning: ") == std::string::npos)
              messages[i].push_back(row.name + ": touch " + std::to_string(touch.index) + " of " + line);
        }
        if (!config.space_prefix.empty() && i == config.space_touch && row.name == config.space_configuration) {
          write_space_ply(integrator.space(), config.space_prefix + ".ply");
          write_space_octomap(integrator.space(), config.space_prefix + ".ot");
        }
        TouchScore s = score_touch(logs[i].truth, parse_frames(out.str()), config.metrics);
        s.configuration = row.name, s.object = object->name, s.touch = touch.index,
        s.style = approach_style_name(touch.style);
        scores[r * n + i] = std::move(s);
      }
      const std::size_t finished = ++done;
      if (progress) progress(finished, n);
    });
  });
  std::vector<std::string> names;
  for (const auto& c : config.configurations) names.push_back(c.name);
  result.table = summarize(scores, names);
  result.scores = std::move(scores);
  result.logs = std::move(logs);
  for (const std::size_t f : failures) result.generator_failures += f;
  for (auto& m : messages) result.failure_messages.insert(result.failure_messages.end(), m.begin(), m.end());
  return result;
}

}  // namespace contactfuse
