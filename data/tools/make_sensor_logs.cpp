// make_sensor_logs — writes the shipped sample sensor logs of data/logs/ and their ground truth.
//
//   make_sensor_logs DATA_DIR OUT_DIR
//
// Each scene is simulated with the library's own models: inverse kinematics (sim/inverse_kinematics:
// damped least squares on forward kinematics) moves the shipped robot's hand, the wrench is the contact force expressed in the
// force-torque sensor frame, taxels follow a Gaussian pressure blob, and the depth camera is ray cast
// against the object mesh with Embree (the hand's occlusion of the object is not modelled). Noise is
// from a fixed seed: the output is the same on every run, and a test checks the shipped files are.
//
//   tactile_touch   the hand moves sideways until finger 1's pad touches a box, then presses
//   force_touch     the same approach; the touch is on finger 3's unsensorised side: only the wrench
//   finger_touch    the hand still; an object presses finger 2's inner side and its compliant distal
//                   joint gives way: the wrench and the finger-pose generator
//   camera_push     finger 1's tip pushes a box across the table; the wrench stays under its noise floor
//                   (a light object) and only the camera sees the object move
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/scene.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/generators/sensor_frame.hpp"  // JointValues
#include "contactfuse/sim/inverse_kinematics.hpp"

using namespace contactfuse;

namespace {

constexpr double kDt = 0.1;  // 10 Hz sensor frames

std::string num(double v) {
  char b[32];
  return std::string(b, std::to_chars(b, b + sizeof b, v).ptr);
}
std::string num4(double v) { return num(std::round(v * 1e4) / 1e4); }  // 0.1 mm / 0.1 mN: compact logs
std::string vec(const Eigen::Vector3d& v, bool round = false) {
  const auto f = round ? num4 : num;
  return "[" + f(v.x()) + ", " + f(v.y()) + ", " + f(v.z()) + "]";
}

/// Uniform noise in [−a, a] from a fixed seed (splitmix64).
struct Noise {
  std::uint64_t state;
  double operator()(double a) {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return a * (2.0 * static_cast<double>(z >> 11) / 9007199254740992.0 - 1.0);
  }
};

struct World {
  RobotDescription model;
  const RobotModel& robot = model.robot;
  const SensorModel& sensors = model.sensors;
  const std::vector<std::string> arm = arm_chain(model.robot, "palm_link");  // the arm's joints, root first
  explicit World(const std::string& data) : model(load_robot_description(data + "/robot")) {}
  const Eigen::Isometry3d& pose(const LinkPoses& p, const std::string& link) const {
    return p.at(static_cast<std::size_t>(robot.link_index(link)));
  }
};

std::string joints_record(double t, const JointValues& q) {
  std::string s = "{\"t\": " + num(t) + ", \"type\": \"joints\", \"positions\": {";
  bool first = true;
  for (const auto& [name, value] : q) s += (first ? "\"" : ", \"") + name + "\": " + num(value), first = false;
  return s + "}}\n";
}

std::string wrench_record(double t, const World& w, const LinkPoses& poses, const Eigen::Vector3d& at,
                          const Eigen::Vector3d& force, Noise& noise, double force_noise, double torque_noise) {
  const Eigen::Isometry3d& s = poses.at(static_cast<std::size_t>(w.sensors.force_torque_link));
  const Eigen::Vector3d f = s.linear().transpose() * force,
                        tau = s.linear().transpose() * (at - s.translation()).cross(force);
  std::string r = "{\"t\": " + num(t) + ", \"type\": \"wrench\", \"wrench\": [";
  for (int i = 0; i < 3; ++i) r += num4(f[i] + noise(force_noise)) + ", ";
  for (int i = 0; i < 3; ++i) r += num4(tau[i] + noise(torque_noise)) + (i < 2 ? ", " : "]}\n");
  return r;
}

std::string truth(const std::vector<Eigen::Vector3d>& contacts) {
  std::string s = "{\"contacts\": [";
  for (std::size_t i = 0; i < contacts.size(); ++i) s += (i ? ", " : "") + vec(contacts[i]);
  return s + "]}\n";
}

void write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

/// The hand pointing down with its palm x along world +y, fingers straight; the arm is solved for each
/// tick. The hand approaches along `direction` 1 cm a tick until tick kTouch, then stays while the
/// contact force ramps up.
struct Approach {
  static constexpr int kTicks = 11, kTouch = 5;
};

/// The contact force of tick k: nothing before the touch, then 1.5 N more each tick.
double press_force_n(int k) { return k >= Approach::kTouch ? 1.5 * (k - Approach::kTouch + 1) : 0.0; }

std::vector<JointValues> approach_joints(const World& w, const Eigen::Vector3d& direction) {
  JointValues q = {{"arm_joint_1", 0.0}, {"arm_joint_2", 0.6}, {"arm_joint_3", 0.0}, {"arm_joint_4", -1.2},
                   {"arm_joint_5", 0.0}, {"arm_joint_6", 0.9}, {"arm_joint_7", 0.0}};
  for (const std::string f : {"finger_1", "finger_2", "finger_3"})
    for (const std::string j : {"_spread_joint", "_proximal_joint", "_distal_joint"})
      if (f != "finger_3" || j != "_spread_joint") q[f + j] = 0.0;  // finger 3's spread joint is fixed
  const Eigen::Vector3d touch_palm(0.70, 0.0, 0.35);
  std::vector<JointValues> out;
  for (int k = 0; k < Approach::kTicks; ++k) {
    const double back = 0.01 * std::max(0, Approach::kTouch - k);
    solve_ik(w.robot, w.arm, "palm_link", frame_of({0, 1, 0}, {0, 0, -1}, touch_palm - back * direction),
             q);  // warm start: last tick
    out.push_back(q);
  }
  return out;
}

void tactile_touch(const World& w, const std::string& out_dir) {
  // Finger 1's pad faces the palm's +x, world +y: the hand moves along +y onto a box.
  const std::vector<JointValues> q = approach_joints(w, {0, 1, 0});
  const TactilePad* pad = nullptr;
  for (const TactilePad& p : w.sensors.pads)
    if (p.id == "finger_1_tip") pad = &p;
  if (pad == nullptr) throw std::runtime_error("the robot's sensors have no pad finger_1_tip");
  Noise noise{1};
  std::string log = "{\"t\": 0, \"type\": \"hand\", \"commanded\": false, \"actuated\": false}\n";
  Eigen::Vector3d contact;
  for (int k = 0; k < Approach::kTicks; ++k) {
    const double t = k * kDt;
    const LinkPoses poses = w.robot.forward_kinematics(q[k]);
    const Eigen::Isometry3d& link = poses.at(static_cast<std::size_t>(pad->link));
    contact = link * pad->taxel_in_link(4, 1);
    const Eigen::Vector3d normal = link.linear() * pad->origin.linear().col(2);  // out of the pad
    const double force = press_force_n(k);
    log += joints_record(t, q[k]);
    log += wrench_record(t, w, poses, contact, -force * normal, noise, 0.05, 0.002);
    log += "{\"t\": " + num(t) +
           ", \"type\": \"tactile\", \"pad\": \"finger_1_tip\", \"rows\": 8, \"cols\": 3, \"values\": [";
    for (int i = 0; i < pad->rows; ++i)
      for (int j = 0; j < pad->cols; ++j) {
        const double d = (link * pad->taxel_in_link(i, j) - contact).norm();
        const double value = 0.5 * force * std::exp(-d * d / (2 * 0.004 * 0.004)) + 0.015 + noise(0.015);
        log += num4(value) + (i == pad->rows - 1 && j == pad->cols - 1 ? "]}\n" : ", ");
      }
  }
  write(out_dir + "/tactile_touch.jsonl", log);
  write(out_dir + "/tactile_touch.truth.json", truth({contact}));
}

void force_touch(const World& w, const std::string& out_dir) {
  // Finger 3's outer side faces the palm's −x, world −y: the hand moves along −y onto an object.
  const std::vector<JointValues> q = approach_joints(w, {0, -1, 0});
  Noise noise{2};
  std::string log = "{\"t\": 0, \"type\": \"hand\", \"commanded\": false, \"actuated\": false}\n";
  Eigen::Vector3d contact;
  for (int k = 0; k < Approach::kTicks; ++k) {
    const double t = k * kDt;
    const LinkPoses poses = w.robot.forward_kinematics(q[k]);
    const Eigen::Isometry3d& distal = w.pose(poses, "finger_3_distal");
    contact = distal * Eigen::Vector3d(0.0099, 0.0, 0.0275);  // on the distal link's outer surface
    const Eigen::Vector3d normal = distal.linear().col(0);
    const double force = press_force_n(k);
    log += joints_record(t, q[k]);
    log += wrench_record(t, w, poses, contact, -force * normal, noise, 0.05, 0.002);
  }
  write(out_dir + "/force_touch.jsonl", log);
  write(out_dir + "/force_touch.truth.json", truth({contact}));
}

void finger_touch(const World& w, const std::string& out_dir) {
  // The hand holds still with finger 2's distal joint at 0.3 rad; from tick 5 an object between the
  // fingers presses finger 2's inner side, and the compliant joint gives way 0.03 rad a tick.
  std::vector<JointValues> q = approach_joints(w, {0, 1, 0});
  Noise noise{4};
  std::string log = "{\"t\": 0, \"type\": \"hand\", \"commanded\": false, \"actuated\": false}\n";
  Eigen::Vector3d contact;
  for (int k = 0; k < Approach::kTicks; ++k) {
    const double t = k * kDt;
    JointValues still = q[Approach::kTouch];
    still["finger_2_distal_joint"] = 0.3 + 0.03 * std::max(0, k - Approach::kTouch + 1);
    const LinkPoses poses = w.robot.forward_kinematics(still);
    const Eigen::Isometry3d& distal = w.pose(poses, "finger_2_distal");
    contact = distal * Eigen::Vector3d(-0.0099, 0.0, 0.0275);  // the inner side: no pad there
    const Eigen::Vector3d inward = distal.linear().col(0);  // into the finger from its inner side
    const double force = press_force_n(k);
    log += joints_record(t, still);
    log += wrench_record(t, w, poses, contact, force * inward, noise, 0.05, 0.002);
  }
  write(out_dir + "/finger_touch.jsonl", log);
  write(out_dir + "/finger_touch.truth.json", truth({contact}));
}

void camera_push(const World& w, const std::string& data_dir, const std::string& out_dir) {
  // The hand points forward (+x) with its palm x along +y; finger 1 straight, fingers 2 and 3 curled back out of
  // the way; finger 1's tip reaches a box at tick 6 and pushes it 8 mm a tick for three ticks.
  JointValues q = {{"arm_joint_1", 0.0},
                   {"arm_joint_2", 0.9},
                   {"arm_joint_3", 0.0},
                   {"arm_joint_4", -1.6},
                   {"arm_joint_5", 0.0},
                   {"arm_joint_6", 0.7},
                   {"arm_joint_7", 0.0},
                   {"finger_1_spread_joint", 0.0},
                   {"finger_1_proximal_joint", 0.0},
                   {"finger_1_distal_joint", 0.0},
                   {"finger_2_spread_joint", 0.0},
                   {"finger_2_proximal_joint", 1.2},
                   {"finger_2_distal_joint", 0.0},
                   {"finger_3_proximal_joint", 1.2},
                   {"finger_3_distal_joint", 0.0}};
  constexpr int kTicks = 10, kTouch = 6;
  const double tip_reach = 0.06 + 0.07 + 0.055 + 0.0099;  // palm origin to finger 1's tip along palm z
  const double face_at_touch = 1.00;  // x of the box's −x face at the touch
  const TriangleMesh box = TriangleMesh::load_obj(data_dir + "/objects/box.obj");  // 6 × 16 × 22 cm, base at z = 0
  const DepthCamera& camera = *w.sensors.camera;
  Noise noise{3};
  std::string log = "{\"t\": 0, \"type\": \"hand\", \"commanded\": false, \"actuated\": false}\n";
  Eigen::Vector3d contact;
  for (int k = 0; k < kTicks; ++k) {
    const double t = k * kDt;
    const double push = 0.008 * std::max(0, k - kTouch);
    const double palm_x = face_at_touch - tip_reach - 0.01 * std::max(0, kTouch - k) + push;
    solve_ik(w.robot, w.arm, "palm_link", frame_of({0, 1, 0}, {1, 0, 0}, {palm_x, 0.0, 0.08}), q);
    const LinkPoses poses = w.robot.forward_kinematics(q);
    contact = w.pose(poses, "finger_1_distal") * Eigen::Vector3d(0, 0, 0.055 + 0.0099);
    Eigen::Isometry3d box_pose = Eigen::Isometry3d::Identity();
    box_pose.translation() = Eigen::Vector3d(face_at_touch + push + 0.03, contact.y(), 0.0);

    // The depth image of the box alone: one ray per pixel (every other pixel after the first frame).
    Scene scene;
    scene.add_mesh("box", box, box_pose);
    scene.commit();
    const Eigen::Isometry3d cam = w.pose(poses, "camera_link") * camera.pose;
    const int stride = k == 0 ? 1 : 2;
    std::vector<double> ox, oy, oz, dx, dy, dz, u_dir[3];
    for (int v = 0; v < camera.height; v += stride)
      for (int u = 0; u < camera.width; u += stride) {
        const Eigen::Vector3d d_opt((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
        const Eigen::Vector3d d = cam.linear() * d_opt;
        ox.push_back(cam.translation().x()), oy.push_back(cam.translation().y()), oz.push_back(cam.translation().z());
        dx.push_back(d.x()), dy.push_back(d.y()), dz.push_back(d.z());
        for (int a = 0; a < 3; ++a) u_dir[a].push_back(d_opt[a]);
      }
    RayHits hits;
    scene.cast_rays({ox, oy, oz, dx, dy, dz, 5.0}, hits);
    std::vector<Eigen::Vector3d> points;  // optical frame: t · d_opt
    for (std::size_t i = 0; i < hits.t.size(); ++i)
      if (std::isfinite(hits.t[i]))
        points.emplace_back(hits.t[i] * u_dir[0][i], hits.t[i] * u_dir[1][i], hits.t[i] * u_dir[2][i]);

    log += joints_record(t, q);
    log += wrench_record(t, w, poses, contact, Eigen::Vector3d::Zero(), noise, 0.2, 0.01);  // light object: noise only
    if (k == 0) {  // the dense first view that builds the occupancy grid, as a PCD file read with PCL
      std::string pcd =
          "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 "
          "1\n";
      pcd += "WIDTH " + std::to_string(points.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
             std::to_string(points.size()) + "\nDATA ascii\n";
      for (const Eigen::Vector3d& p : points) pcd += num4(p.x()) + " " + num4(p.y()) + " " + num4(p.z()) + "\n";
      write(out_dir + "/camera_push_first_view.pcd", pcd);
      log += "{\"t\": " + num(t) +
             ", \"type\": \"points\", \"frame\": \"camera\", \"pcd\": \"camera_push_first_view.pcd\"}\n";
    } else {
      log += "{\"t\": " + num(t) + ", \"type\": \"points\", \"frame\": \"camera\", \"points\": [";
      for (std::size_t i = 0; i < points.size(); ++i) log += (i ? ", " : "") + vec(points[i], true);
      log += "]}\n";
    }
    const Eigen::Quaterniond r(box_pose.linear());
    log += "{\"t\": " + num(t) + ", \"type\": \"object_pose\", \"mesh\": \"../objects/box.obj\", \"position\": " +
           vec(box_pose.translation()) + ", \"orientation\": [" + num(r.x()) + ", " + num(r.y()) + ", " + num(r.z()) +
           ", " + num(r.w()) + "]}\n";
  }
  write(out_dir + "/camera_push.jsonl", log);
  write(out_dir + "/camera_push.truth.json", truth({contact}));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: make_sensor_logs DATA_DIR OUT_DIR\n";
    return 2;
  }
  try {
    const World world(argv[1]);
    tactile_touch(world, argv[2]);
    force_touch(world, argv[2]);
    finger_touch(world, argv[2]);
    camera_push(world, argv[1], argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "make_sensor_logs: " << e.what() << '\n';
    return 1;
  }
  std::cout << "wrote " << argv[2]
            << "/{tactile_touch,force_touch,finger_touch,camera_push}.jsonl and their .truth.json\n";
  return 0;
}
