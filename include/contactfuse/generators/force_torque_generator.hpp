// contactfuse — the force-torque hypotheses generator (seed §4.4.3, Fig. 4.4).
//
//   ForceTorqueGenerator ft(robot, sensors, config);
//   HypothesisCloud cloud = ft.generate(force_n, torque_nm, poses, t_s);   wrench in the sensor frame
//   = ft.line_of_action(ft.contact_wrench(reading, poses), poses, t_s)    the two steps; between them
//     the set's built-in takes off the offset (wrench_bias.hpp) and averages (steady_wrench.hpp)
//
// Single-contact: below the force noise floor the cloud is empty. Otherwise the torque's component
// along f (noise: a point contact has none) is removed and the line of action τ = d × f (Eq. 4.8) is sampled three ways (Eq. 4.9, one family per non-zero force component) across
// the hand's bounding box grown by a margin, the samples within a tolerance of the hand's sphere model
// are kept (none within it, but some within miss_tolerance_m: the nearest approach, projected onto the
// hand), and each gets 1/n (Eq. 4.1) and the measured force, in the root frame.
// Sign convention: the wrench is what the environment exerts on the hand. A contact can only push, so
// by default (`push_only`, not in the seed) a sample is kept only where that force points into the
// hand's surface (f · outward normal ≤ 0): where the line leaves the hand again it would have to pull.
// Lifetime: the RobotModel must outlive the generator (it is held by reference).
// Thread-safety: generate() is const and may run concurrently.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "contactfuse/generators/steady_wrench.hpp"
#include "contactfuse/generators/wrench_bias.hpp"
#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/core/types.hpp"

namespace contactfuse {

struct ForceTorqueGeneratorConfig {
  std::string source = "force_torque";  ///< the clouds' source id, non-empty
  double force_noise_floor_n = 1.0;  ///< |f| below this: no contact [N], > 0
  double box_margin_m = 0.02;  ///< growth of the hand's bounding box [m], ≥ 0
  double sample_step_m = 0.0005;  ///< spacing of samples along each family's free coordinate [m], ≥ 1e-6
  /// Keep samples with |signed distance to the hand| ≤ this [m], > 0. 1 cm (first value 3 mm): the
  /// real surface is off the sphere model by millimetres and the joints by milliradians, so a line of
  /// action through the true contact can pass a few millimetres from the model; measured on the touch
  /// experiment with the model errors, seeds 1–3, Force / All matched at the hold: 3 mm 92 / 151,
  /// 5 mm 96 / –, 7 mm 99 / 154, 1 cm 102 / 156, 1.5 cm 110 / 149 of 174 (docs/generators.md).
  double surface_tolerance_m = 0.01;
  /// When no sample is that close, but the line passes within this of the hand [m] (not in the seed):
  /// its nearest approach, projected onto the hand, is the contact. A 1.5 N push read with 0.1 N of
  /// noise puts the line ~1.2 cm off at a fingertip 20 cm from the sensor. ≤ surface_tolerance_m: off.
  double miss_tolerance_m = 0.03;
  /// A force component under this fraction of |f| does not sample its family of Eq. 4.9 (dividing by
  /// it would stretch the line across the whole box). In (0, 1/√3], so the largest component, at
  /// least |f|/√3, always samples. First implementation's value, not yet tuned.
  double component_floor = 0.01;
  bool push_only = true;  ///< drop samples where f would pull the surface (false: the seed's rule)
  /// With push_only, a sample is kept only where the force on the hand lies within this half-angle
  /// [rad] of the inward surface normal: a contact's force lies in its friction cone (atan μ: 17° for
  /// μ 0.3), widened for the sensor's bias. π/2 keeps every pushing sample (the earlier rule). A push
  /// along a straight finger has its line of action graze the finger's side, where the normal is
  /// across the force: those samples are dropped. In (0, π/2]; chosen on the touch experiment
  /// (docs/experiment.md).
  double friction_cone_rad = 1.0;
  /// Keep only where the line of action first enters the hand (not in the seed): coming along the
  /// force from the object's side, the contact is the first place the line meets the hand; a later
  /// meeting would need the object inside the hand. The kept samples are ordered along f and cut at
  /// the first gap longer than entry_gap_m. false: every place on the line. A single push along a
  /// finger met the finger's tip and, 14 cm behind it along the same line, the palm's edge: two
  /// contacts for one.
  bool first_entry_only = true;
  double entry_gap_m = 0.01;  ///< > 0
  std::vector<std::string> hand_links;  ///< links whose spheres form the hand; empty = the sensor link's descendants
  /// The sensor's offset estimated from contact-free readings and taken off each reading before its
  /// line of action (wrench_bias.hpp; not in the seed). Applied by the set's built-in, which keeps
  /// state between frames; generate() below is the stateless step and does not apply it.
  WrenchBiasConfig bias;
  /// Then a steady contact's readings averaged (steady_wrench.hpp; not in the seed), by the built-in too.
  SteadyWrenchConfig steady;

  /// Throws InputError naming the first bad field (hand_links are checked against the robot by the
  /// generator's constructor, which calls this).
  void validate() const;
  friend bool operator==(const ForceTorqueGeneratorConfig&, const ForceTorqueGeneratorConfig&) = default;
};

class ForceTorqueGenerator {
 public:
  /// Throws ModelError when the sensors have no force-torque link or a hand link is unknown, and
  /// InputError for a bad config (ForceTorqueGeneratorConfig::validate).
  ForceTorqueGenerator(const RobotModel& robot, const SensorModel& sensors, ForceTorqueGeneratorConfig config = {});

  /// line_of_action(contact_wrench(reading)): the wrench is taken as the contacts' but for the hand's weight.
  [[nodiscard]] HypothesisCloud generate(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm,
                                         const LinkPoses& poses, double t_s) const;
  /// The reading less the hand's weight at `poses` when sensors.yml gives the hand's mass, else the
  /// reading. Throws InputError for a non-finite reading or poses that do not match the robot.
  [[nodiscard]] Wrench contact_wrench(const Wrench& reading, const LinkPoses& poses) const;
  /// The hypotheses of a wrench that is the contacts' alone, in the sensor frame (Eq. 4.8–4.9).
  [[nodiscard]] HypothesisCloud line_of_action(const Wrench& contact, const LinkPoses& poses, double t_s) const;

  [[nodiscard]] const std::vector<std::string>& hand_links() const { return hand_; }

 private:
  const RobotModel& robot_;
  int sensor_link_;
  ForceTorqueGeneratorConfig config_;
  std::optional<double> hand_mass_kg_;  // sensors.yml's gravity correction, when given
  Eigen::Vector3d hand_com_m_;
  std::vector<std::string> hand_;
};

}  // namespace contactfuse
