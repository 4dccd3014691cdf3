#include "contactfuse/generators/steady_wrench.hpp"

#include <cmath>

#include "contactfuse/core/types.hpp"
#include "generators/wrench_mean.hpp"

namespace contactfuse {
namespace {

/// The point of the line of action nearest the sensor's origin: f × τ / |f|² (τ = d × f, Eq. 4.8).
Eigen::Vector3d line_foot(const Wrench& w) {
  const double f2 = w.force_n.squaredNorm();
  return f2 > 0 ? Eigen::Vector3d(w.force_n.cross(w.torque_nm) / f2) : Eigen::Vector3d::Zero();
}

}  // namespace

void SteadyWrenchConfig::validate() const {
  if (max_frames < 1) throw InputError("force-torque steady average: max_frames must be >= 1");
  if (!(std::isfinite(gate_n) && gate_n > 0))
    throw InputError("force-torque steady average: gate_n must be finite and > 0");
  if (!(std::isfinite(gate_m) && gate_m > 0))
    throw InputError("force-torque steady average: gate_m must be finite and > 0");
}

SteadyWrench::SteadyWrench(SteadyWrenchConfig config) : config_(config) { config_.validate(); }

Wrench SteadyWrench::average(const Wrench& reading) {
  if (!reading.force_n.allFinite() || !reading.torque_nm.allFinite()) throw InputError("wrench is NaN or infinite");
  if (!config_.enabled) return reading;
  if (!run_.empty()) {
    const bool agrees = (reading.force_n - mean_.force_n).norm() <= config_.gate_n &&
                        (line_foot(reading) - line_foot(mean_)).norm() <= config_.gate_m;
    if (!agrees) run_.clear();
  }
  run_.push_back(reading);
  if (run_.size() > static_cast<std::size_t>(config_.max_frames)) run_.pop_front();
  mean_ = mean_of(run_);
  return mean_;
}

}  // namespace contactfuse
