// contactfuse — a steady contact's wrench averaged over the readings that agree (not in the seed).
//
//   SteadyWrench steady(config);                               one per log, stateful
//   const Wrench mean = steady.average(contact);               after WrenchBias::remove
//
// One reading's line of action is as good as its noise: a 1.5 N push read with 0.1 N of noise per axis
// puts the line ~1.2 cm off at a fingertip 20 cm from the sensor (τ = d × f, Eq. 4.8), enough to miss
// the finger. While the hand holds a contact the wrench does not change, so the mean of the readings
// since it settled is the better estimate (the noise falls as 1/√n). A reading joins the run when its
// force lies within `gate_n` of the run's mean and its line of action within `gate_m` of the mean's
// (the foot of the perpendicular from the sensor's origin); otherwise the run restarts at it, so a
// push that changes is followed at once and only a steady one is averaged. At most `max_frames`.
#pragma once

#include <deque>

#include "contactfuse/generators/sensor_frame.hpp"

namespace contactfuse {

struct SteadyWrenchConfig {
  bool enabled = true;  ///< false: each reading as it is (the seed)
  int max_frames = 5;  ///< ≥ 1: readings in the mean at most
  double gate_n = 0.5;  ///< > 0 [N]
  double gate_m = 0.03;  ///< > 0 [m]

  /// Throws InputError naming the first bad field.
  void validate() const;
  friend bool operator==(const SteadyWrenchConfig&, const SteadyWrenchConfig&) = default;
};

class SteadyWrench {
 public:
  /// Throws InputError for a bad config (SteadyWrenchConfig::validate).
  explicit SteadyWrench(SteadyWrenchConfig config = {});

  /// The mean of the current run of agreeing readings, this one included. Throws InputError for a
  /// non-finite reading.
  [[nodiscard]] Wrench average(const Wrench& reading);
  [[nodiscard]] int frames() const { return static_cast<int>(run_.size()); }

 private:
  SteadyWrenchConfig config_;
  std::deque<Wrench> run_;  // the readings of the current steady run, oldest first
  Wrench mean_{};  // mean_of(run_), as the last call returned it (run_ changes only there)
};

}  // namespace contactfuse
