// contactfuse — the tactile hypotheses generator (seed §4.4.2, Eq. 4.6).
//
//   TactileGenerator tactile(robot, sensors, config);
//   HypothesisCloud cloud = tactile.generate("finger_1_tip", values, poses, t_s);   rows × cols, row-major
//
// Multi-contact (Eq. 4.2): every taxel above the noise floor becomes a hypothesis at its position in
// the root frame (pad geometry and forward kinematics), with the value law of Eq. 4.4: value / max of
// the frame. Several pads can be passed at once (their maximum is shared, as one sensor's reading).
// The floor is estimated from the data by default (not in the seed): per taxel a baseline and per pad
// a noise σ from the pad's contact-free frames, so that a sensor noisier than the one the defaults were
// tuned on does not turn its noise into contacts.
// Thread-safety: generate() updates the floor's estimate; one thread at a time.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/core/types.hpp"

namespace contactfuse {

struct TactileGeneratorConfig {
  std::string source = "tactile";  ///< the clouds' source id, non-empty
  /// Taxel values at or below this are not contacts (§4.3.1: filter first), ≥ 0, in the pad's units.
  /// First implementation's value, not yet tuned.
  double noise_floor = 0.05;
  /// A taxel above the floor with no 8-neighbour above it is dropped (and not used for the Eq. 4.4
  /// maximum): a pressing object loads a patch, a spike or an electrical glitch one taxel. Off is the
  /// seed's method. On by default: on the touch experiment (seed 1) it cut All's false contacts from 83
  /// to 14 and its ε from 1.22 to 1.16 cm, with every detection kept (docs/experiment.md).
  bool drop_isolated_taxels = true;
  /// Estimate the floor from the data (not in the seed): per taxel its baseline (mean) and per pad its
  /// noise σ (pooled over the pad's taxels) from contact-free frames, which no taxel of the pad exceeds
  /// its floor in (the first floor_min_frames frames: no taxel above tare_max). Then a taxel counts when
  /// it exceeds baseline + max(floor_sigmas · σ, noise_floor), and its value for Eq. 4.4 is the excess
  /// over the baseline. Until a pad has floor_min_frames contact-free frames only a load counts: a raw
  /// value above max(noise_floor, tare_max).
  /// The estimate follows a drifting baseline over the last floor_window_frames contact-free frames.
  /// Measured on the touch experiment (docs/experiment.md): doubling the sensor noise no longer
  /// multiplies Tactile's false contacts.
  bool estimate_floor = true;
  double floor_sigmas = 5.0;  ///< > 0: a taxel's noise exceeds 5σ once in ~3.5 million frames
  int floor_min_frames = 3;  ///< ≥ 1
  int floor_window_frames = 100;  ///< ≥ floor_min_frames
  double tare_max = 0.25;  ///< > 0, pad units: a taxel above this in a warm-up frame means a load

  /// Throws InputError naming the first bad field. The generator's constructor calls it.
  void validate() const;
  friend bool operator==(const TactileGeneratorConfig&, const TactileGeneratorConfig&) = default;
};

class TactileGenerator {
 public:
  /// Throws InputError for a bad config (TactileGeneratorConfig::validate).
  TactileGenerator(const RobotModel& robot, const SensorModel& sensors, TactileGeneratorConfig config = {});

  /// Throws InputError for an unknown pad, a wrong number of values, or a negative or non-finite value.
  [[nodiscard]] HypothesisCloud generate(const std::vector<TactileReading>& readings, const LinkPoses& poses,
                                         double t_s);
  /// A pad's current floor above its baseline (floor_sigmas · σ, at least noise_floor) and its frames
  /// of estimate; while warming up max(noise_floor, tare_max) on raw values (noise_floor alone when
  /// estimate_floor is off).
  [[nodiscard]] std::pair<double, int> floor_of(const std::string& pad) const;

 private:
  struct PadFloor {
    int frames = 0;
    std::vector<double> mean, variance;  // per taxel
  };
  std::vector<PadFloor> floors_;  // per sensors_.pads
  void update_floors(const std::vector<TactileReading>& readings, const std::vector<std::size_t>& pad_index,
                     const std::vector<double>& floor, const std::vector<bool>& estimated);
  SensorModel sensors_;  // a copy: small, and no lifetime to get wrong
  std::size_t links_ = 0;
  TactileGeneratorConfig config_;
};

}  // namespace contactfuse
