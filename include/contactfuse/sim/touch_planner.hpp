// contactfuse — simulated touches of the seed's validation experiment (§4.7.1): the robot's hand
// approaches an object resting on the table from a seeded direction, stops at first contact plus a
// small push (the object slides on under the push) and holds. Every frame carries the exact ground
// truth (contact_truth.hpp) and the contact forces, from which the sensor models make readings.
//
//   std::vector<SimulatedTouch> t = plan_touches(robot, sensors, "box", mesh, 15, TouchPlanConfig{});
//
// Per touch: direction d = (cos e cos ψ, cos e sin ψ, −sin e) from a Halton point (bases 2, 3) with a
// seeded shift, ψ within ±max_azimuth_rad of the robot-to-object direction (+x), e in
// [0, max_elevation_rad] (from the side to from above); an aim point at a seeded height of the object.
// Three approach styles take turns (touch i is scheduled with styles[i mod n]):
//   fingertip — finger 1 straight, fingers 2 and 3 curled, palm z along d: finger 1's tip leads;
//   pads      — fingers 1 and 2 straight and level, one 5 cm above the other, finger 3 curled; the
//               pads face the surface ahead (against the horizontal part of its normal where the aim
//               line meets it, else d's horizontal part), the fingers lie level across it: a vertical
//               wall often meets both pads at once (two simultaneous contacts);
//   palm      — fingers straight, palm y along d, palm z horizontal across it: the palm's side face
//               leads (no tactile pad there: only the wrench, the camera and the models can tell),
//               and a rounded object may meet a finger's side as well.
// A candidate that cannot touch as scheduled (a pads touch whose first contact is not on pads: a flat
// face wider than the fingers, which the palm's edge meets first; a palm touch without a contact on
// the palm; any touch whose contact is gone by the last frame) is tried in the next style.
// The hand is placed far back along −d with its lead point (fingertip: the palm origin; pads: the
// midpoint of the leading pads; palm: the middle of the palm's side face) on the aim line, and sphere-traced along d to its exact first contact; ticks before contact_tick stand off by
// standoff_step_m a tick, then the palm pushes push_per_tick_m a tick for push_ticks ticks and holds.
// The object stays until the hand is contact_compliance_m in, then slides along the horizontal part of
// d with the hand. The arm is solved by inverse kinematics at every tick (warm started). A candidate
// whose approach misses the object, is out of reach, or touches with the arm or the table is skipped
// for the next Halton point (at most 20 × count candidates, then InputError naming the object).
// Deterministic for a seed; thread-safety: pure.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/model/scene.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/sim/contact_truth.hpp"

namespace contactfuse {

/// How the hand meets the object (see the top of this header).
enum class ApproachStyle { kFingertip, kPads, kPalm };
[[nodiscard]] const char* approach_style_name(ApproachStyle style);

struct TouchPlanConfig {
  Eigen::Vector2d object_xy_m{0.85, 0.0};  ///< where the object's reference point rests on the table (z = 0)
  double tick_s = 0.1;  ///< 10 Hz frames, as the shipped sample logs
  int contact_tick = 4;  ///< the tick of first contact
  int ticks = 11;  ///< frames per touch
  double standoff_step_m = 0.015;  ///< before contact the hand is this much farther back a tick
  double push_per_tick_m = 0.004;  ///< after contact the palm advances this much a tick …
  int push_ticks = 2;  ///< … for this many ticks (8 mm in all), then holds
  double contact_compliance_m = 0.002;  ///< the object starts to slide once the hand is this far in
  double contact_stiffness_n_per_m = 2000;  ///< contact force = stiffness × depth (4 N at 2 mm)
  /// Coulomb friction at the robot–object contact: a tangential force of up to μ × the normal force
  /// against the hand's motion relative to the object's surface (kept, stuck, through the hold). 0.3:
  /// dry plastic or painted metal on a hard rubber pad (0.3–0.6); 0 = the frictionless contact of the
  /// earlier experiment. Changes the wrench only, not where the contact is.
  double friction_coefficient = 0.3;
  /// The object is fixed to the table, as in the seed (§4.7.1, "the object is fixed and cannot be
  /// moved"): it never slides, and the hand presses at most fixed_push_m past first contact.
  bool object_fixed = false;
  double fixed_push_m = 0.003;  ///< 6 N at the default stiffness
  double max_azimuth_rad = 1.2;  ///< approach directions within ±69° of the robot's +x
  double max_elevation_rad = 0.9;  ///< from horizontal to 52° downward
  double aim_height_min = 0.3, aim_height_max = 0.8;  ///< aim at this fraction of the object's height
  /// Touch i (in planning order) uses styles[i % size]. Default: in turn, so a third of the touches
  /// lead with a finger pad (the tactile row needs them; many of those make two contacts) and a third
  /// with the palm, where no sensor but the wrench is.
  std::vector<ApproachStyle> styles{ApproachStyle::kFingertip, ApproachStyle::kPads, ApproachStyle::kPalm};
  std::uint64_t seed = 1;
  void validate() const;
  friend bool operator==(const TouchPlanConfig&, const TouchPlanConfig&) = default;
};

struct TouchFrame {
  double t_s = 0.0;
  JointValues joints;  ///< true joint values (encoders add their noise)
  Eigen::Isometry3d object_pose = Eigen::Isometry3d::Identity();  ///< true, mesh frame → root
  std::vector<TrueContact> contacts;  ///< exact truth of this frame
  std::vector<Eigen::Vector3d> forces_on_robot_n;  ///< per contact, root frame, from the object into the robot
};

struct SimulatedTouch {
  std::string object;
  int index = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< unit, the hand's motion
  ApproachStyle style = ApproachStyle::kFingertip;
  std::vector<TouchFrame> frames;
};

/// `count` touches of the object (a mesh resting on the table with its reference point at the origin
/// of its frame, base at z = 0, as the shipped objects are). Throws ModelError when the robot lacks
/// palm_link, or for the pads style has no tactile pad facing palm +x with its fingers straight.
[[nodiscard]] std::vector<SimulatedTouch> plan_touches(const RobotModel& robot, const SensorModel& sensors,
                                                       const std::string& object, const TriangleMesh& mesh, int count,
                                                       const TouchPlanConfig& config = {});

}  // namespace contactfuse
