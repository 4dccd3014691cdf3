// contactfuse — a simulated tactile pad (issue 9, design §3): a resistive taxel array in the class of
// the Weiss DSA 9205 the seed's hands carry (§4.4.1, 12-bit readings, a few millimetres pitch).
//
//   TactileModel pad(sensors.pads[0], {}, run_seed, "box/3");      dead taxels and baselines of the run
//   TactileReading r = pad.measure(contacts, poses, noise);        one frame: rows × cols values, row-major
//
// A contact presses the pad when it lies on the pad's area: in the pad frame (x along rows, y along
// cols, z out of the skin) |x| ≤ rows·pitch/2, |y| ≤ cols·pitch/2, z within [−depth − max_behind_m,
// max_above_m] (the pad is flat, the finger under it curved), and the object faces the pad: the
// contact normal (object → robot) n has −n·z ≥ min_facing_cos. Its normal load F = max(0, −f·z) spreads
// as a Gaussian footprint of σ = a/2 + footprint_sigma_m, a = √(2 R depth) the Hertzian contact radius
// of a sphere of radius R pressed `depth` into a flat, integrated over each taxel's square (so the
// taxels of a centred contact sum to gain·F). Then per taxel: + baseline, + noise, + rare spikes
// (the false taxels the seed's Eq. 4.4 must filter, §4.3.1), saturation, 12-bit steps; a dead taxel
// reads 0. Every σ and probability × noise_scale.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/sim/sensor_models.hpp"

namespace contactfuse {

struct TactileModelConfig {
  double gain_per_n = 1.0;  ///< > 0, units per newton of normal load (the generator's 0.05 floor = 50 mN)
  double saturation = 4.0;  ///< > 0, units: the most a taxel reads (4 N on one taxel)
  int adc_bits = 12;  ///< in [1, 24]: 2^bits − 1 steps over [0, saturation] (DSA 9205: 12 bits)
  double curvature_radius_m = 0.0099;  ///< > 0, R of the skin under the pad (the shipped distal spheres)
  double footprint_sigma_m = 0.0015;  ///< ≥ 0, the elastomer's spread added to a/2
  double max_behind_m = 0.001;  ///< ≥ 0, a contact this far below the pad plane (beyond its depth) still presses
  double max_above_m = 0.004;  ///< ≥ 0, … and this far above it (a flat pad over a curved finger)
  double min_facing_cos = 0.5;  ///< in [−1, 1]: the object within 60° of the pad's normal
  double baseline_max = 0.02;  ///< ≥ 0, per-taxel offset U[0, this], fixed for the run (units)
  double noise_sigma = 0.012;  ///< ≥ 0, per taxel per frame (units)
  double spike_probability = 2e-4;  ///< in [0, 1], per taxel per frame: a false taxel
  double spike_min = 0.05;  ///< ≥ 0, a spike adds U[spike_min, spike_max] (units)
  double spike_max = 0.3;  ///< ≥ spike_min
  double dead_fraction = 0.02;  ///< in [0, 1]: each taxel is dead for the run with this probability
  double noise_scale = 1.0;  ///< ≥ 0, multiplies the σ, the baseline, and the two probabilities

  void validate() const;  ///< throws InputError naming the first bad field
  friend bool operator==(const TactileModelConfig&, const TactileModelConfig&) = default;
};

class TactileModel {
 public:
  /// Throws InputError for a bad config or a pad outside its limits. The run's dead taxels and
  /// baselines come from the stream (run_seed, key + "/" + pad.id + "/fixed").
  TactileModel(const TactilePad& pad, TactileModelConfig config, std::uint64_t run_seed, std::string_view key);

  /// One frame. Draws three numbers per taxel from `noise` whatever the contacts, so a stream stays
  /// aligned across frames. Throws InputError when poses do not hold the pad's link.
  [[nodiscard]] TactileReading measure(std::span<const ContactForce> contacts, const LinkPoses& poses,
                                       NoiseStream& noise) const;

  /// The pad frame in the root frame.
  [[nodiscard]] Eigen::Isometry3d pad_pose(const LinkPoses& poses) const;
  /// Whether the contact lies on the pad's area and faces it (the rule above).
  [[nodiscard]] bool presses(const TrueContact& contact, const Eigen::Isometry3d& pad_pose) const;
  [[nodiscard]] const std::vector<char>& dead() const { return dead_; }  ///< per taxel, row-major
  [[nodiscard]] const std::vector<double>& baseline() const { return baseline_; }  ///< per taxel, units
  [[nodiscard]] double step() const { return step_; }  ///< one ADC count, units

 private:
  TactilePad pad_;
  TactileModelConfig config_;
  double step_;
  std::vector<char> dead_;
  std::vector<double> baseline_;
};

}  // namespace contactfuse
