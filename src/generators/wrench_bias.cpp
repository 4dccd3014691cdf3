#include "contactfuse/generators/wrench_bias.hpp"

#include <cmath>

#include "contactfuse/core/types.hpp"
#include "generators/wrench_mean.hpp"

namespace contactfuse {

void WrenchBiasConfig::validate() const {
  if (min_frames < 1) throw InputError("force-torque bias: min_frames must be >= 1");
  if (window_frames < min_frames) throw InputError("force-torque bias: window_frames must be >= min_frames");
  if (!(std::isfinite(gate_n) && gate_n > 0)) throw InputError("force-torque bias: gate_n must be finite and > 0");
  if (!(std::isfinite(warmup_gate_n) && warmup_gate_n > 0))
    throw InputError("force-torque bias: warmup_gate_n must be finite and > 0");
}

WrenchBias::WrenchBias(WrenchBiasConfig config) : config_(config) { config_.validate(); }

Wrench WrenchBias::remove(const Wrench& reading) {
  if (!reading.force_n.allFinite() || !reading.torque_nm.allFinite()) throw InputError("wrench is NaN or infinite");
  if (!config_.enabled) return reading;
  Wrench contact{reading.force_n - offset_.force_n, reading.torque_nm - offset_.torque_nm};
  const bool warming_up = window_.size() < static_cast<std::size_t>(config_.min_frames);
  if (contact.force_n.norm() < (warming_up ? config_.warmup_gate_n : config_.gate_n)) {  // contact-free: a tare sample
    window_.push_back(reading);
    if (window_.size() > static_cast<std::size_t>(config_.window_frames)) window_.pop_front();
    if (window_.size() >= static_cast<std::size_t>(config_.min_frames)) {
      offset_ = mean_of(window_);
    }
  }
  return contact;
}

}  // namespace contactfuse
