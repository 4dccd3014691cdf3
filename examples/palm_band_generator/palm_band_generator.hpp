// An example generator from outside the library: while the wrist feels more than threshold_n, every
// sphere of one link (the palm, by default) is a candidate contact, 1/n each (Eq. 4.1's single-contact
// rule). A crude prior, not a method: it shows the seam (contactfuse/generators/generator.hpp).
#pragma once

#include <contactfuse/generators/generator.hpp>

class PalmBandGenerator final : public contactfuse::Generator {
 public:
  /// options: link (default palm_link), threshold_n (default 1.0, > 0). Throws InputError naming them.
  PalmBandGenerator(const contactfuse::RobotModel& robot, const contactfuse::GeneratorOptions& options);
  [[nodiscard]] unsigned inputs() const override { return contactfuse::kWrenchInput; }
  contactfuse::HypothesisCloud generate(const contactfuse::SensorFrame& frame,
                                        const contactfuse::GeneratorContext& context) override;

 private:
  int link_ = -1;
  double threshold_n_ = 1.0;
};

/// Registers it as "palm_band" (once).
void register_palm_band_generator();
