// contactfuse — the force-torque sensor's offset, estimated from contact-free frames (not in the seed).
//
//   WrenchBias bias(config);                                  one per log, stateful
//   const Wrench contact = bias.remove(reading);              reading minus the offset; learns when free
//
// A wrist sensor reads the contacts' wrench plus an offset: its tare residual, thermal drift and what
// gravity compensation leaves of the hand's weight. The seed takes the reading as the contact wrench;
// against a 2 N push, 0.25 N of offset turns the line of action by 7° and moves it 2–3 cm at the
// fingertip, 20 cm from the sensor (τ = d × f, Eq. 4.8). A robot tares its sensor while nothing touches
// it; this does so on the log: the offset is the mean of the last `window_frames` contact-free readings,
// and a reading is contact-free when it lies within `gate_n` of the current estimate. Until `min_frames`
// such readings have been seen, a reading passes unchanged and one under `warmup_gate_n` (the force
// generator's noise floor: what it would not call a contact anyway) is contact-free; an offset larger
// than that must be tared by the producer.
// What it cannot know: a log that starts in contact (its first readings are not free, so none are
// learnt until the contact ends), or a press that grows slower than about gate_n every window_frames/2
// readings (it is learnt as offset). Gravity compensation for a reorienting hand belongs in sensors.yml
// (hand_mass_kg): the estimate is held through a contact, whatever the hand's orientation does then.
#pragma once

#include <deque>

#include <Eigen/Core>

#include "contactfuse/generators/sensor_frame.hpp"

namespace contactfuse {

struct WrenchBiasConfig {
  bool enabled = true;  ///< false: readings pass unchanged (the seed)
  int min_frames = 3;  ///< ≥ 1: contact-free readings before the estimate is used
  int window_frames = 20;  ///< ≥ min_frames: the estimate is the mean of the last this many
  double gate_n = 0.5;  ///< > 0: |f − offset| under this is contact-free [N]
  double warmup_gate_n = 1.0;  ///< > 0: before min_frames, |f| under this is contact-free [N]

  /// Throws InputError naming the first bad field.
  void validate() const;
  friend bool operator==(const WrenchBiasConfig&, const WrenchBiasConfig&) = default;
};

class WrenchBias {
 public:
  /// Throws InputError for a bad config (WrenchBiasConfig::validate).
  explicit WrenchBias(WrenchBiasConfig config = {});

  /// The reading less the current offset estimate; a contact-free reading is then added to the
  /// estimate (it takes effect from the next reading). Throws InputError for a non-finite reading.
  [[nodiscard]] Wrench remove(const Wrench& reading);

  /// The offset now taken off readings (zero while warming up), and how many readings it averages.
  [[nodiscard]] const Wrench& offset() const { return offset_; }
  [[nodiscard]] int frames() const { return static_cast<int>(window_.size()); }

 private:
  WrenchBiasConfig config_;
  std::deque<Wrench> window_;  // the last contact-free readings, oldest first
  Wrench offset_;  // sum_ / size once min_frames are in, else zero
};

}  // namespace contactfuse
