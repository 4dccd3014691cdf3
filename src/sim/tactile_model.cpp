#include "contactfuse/sim/tactile_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "contactfuse/core/errors.hpp"

namespace contactfuse {
namespace {

void require(bool ok, const char* field, const char* rule) {
  if (!ok) throw InputError(std::string("tactile model: ") + field + " must be " + rule);
}

/// ∫ over [centre − half, centre + half] of the normal density N(mean, σ²); a point mass when σ = 0.
double interval_mass(double centre, double half, double mean, double sigma) {
  if (sigma <= 0) return std::abs(mean - centre) <= half ? 1.0 : 0.0;
  const double k = 1.0 / (std::sqrt(2.0) * sigma);
  return 0.5 * (std::erf((centre + half - mean) * k) - std::erf((centre - half - mean) * k));
}

}  // namespace

void TactileModelConfig::validate() const {
  const auto finite_ge = [](double v, double lo) { return std::isfinite(v) && v >= lo; };
  require(finite_ge(gain_per_n, 0) && gain_per_n > 0, "gain_per_n", "finite and > 0");
  require(finite_ge(saturation, 0) && saturation > 0, "saturation", "finite and > 0");
  require(adc_bits >= 1 && adc_bits <= 24, "adc_bits", "in [1, 24]");
  require(finite_ge(curvature_radius_m, 0) && curvature_radius_m > 0, "curvature_radius_m", "finite and > 0");
  require(finite_ge(footprint_sigma_m, 0), "footprint_sigma_m", "finite and >= 0");
  require(finite_ge(max_behind_m, 0), "max_behind_m", "finite and >= 0");
  require(finite_ge(max_above_m, 0), "max_above_m", "finite and >= 0");
  require(min_facing_cos >= -1 && min_facing_cos <= 1, "min_facing_cos", "in [-1, 1]");
  require(finite_ge(baseline_max, 0), "baseline_max", "finite and >= 0");
  require(finite_ge(noise_sigma, 0), "noise_sigma", "finite and >= 0");
  require(spike_probability >= 0 && spike_probability <= 1, "spike_probability", "in [0, 1]");
  require(finite_ge(spike_min, 0), "spike_min", "finite and >= 0");
  require(finite_ge(spike_max, spike_min), "spike_max", "finite and >= spike_min");
  require(dead_fraction >= 0 && dead_fraction <= 1, "dead_fraction", "in [0, 1]");
  require(finite_ge(noise_scale, 0), "noise_scale", "finite and >= 0");
}

TactileModel::TactileModel(const TactilePad& pad, TactileModelConfig config, std::uint64_t run_seed,
                           std::string_view key)
    : pad_(pad), config_(config) {
  config_.validate();
  if (!pad_.within_limits() || !(pad_.pitch_m > 0) || pad_.link < 0)
    throw InputError("tactile model: pad '" + pad_.id + "' is not a valid grid");
  step_ = config_.saturation / static_cast<double>((1 << config_.adc_bits) - 1);
  // Faults of the run, drawn once: which taxels are dead and each one's offset.
  NoiseStream fixed(run_seed, std::string(key) + "/" + pad_.id + "/fixed");
  const std::size_t n = static_cast<std::size_t>(pad_.rows) * static_cast<std::size_t>(pad_.cols);
  const double dead_p = scaled_probability(config_.dead_fraction, config_.noise_scale);
  dead_.resize(n), baseline_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    dead_[k] = fixed.bernoulli(dead_p);
    baseline_[k] = fixed.uniform(0.0, config_.baseline_max * config_.noise_scale);
  }
}

Eigen::Isometry3d TactileModel::pad_pose(const LinkPoses& poses) const {
  if (static_cast<std::size_t>(pad_.link) >= poses.size())
    throw InputError("tactile model: no pose for pad '" + pad_.id + "''s link");
  return poses[static_cast<std::size_t>(pad_.link)] * pad_.origin;
}

bool TactileModel::presses(const TrueContact& contact, const Eigen::Isometry3d& pad_pose) const {
  const Eigen::Vector3d q = pad_pose.inverse() * contact.position_m;
  const Eigen::Vector3d out = pad_pose.linear().col(2);  // the pad's normal, out of the skin
  return std::abs(q.x()) <= pad_.rows * pad_.pitch_m / 2 && std::abs(q.y()) <= pad_.cols * pad_.pitch_m / 2 &&
         q.z() >= -contact.depth_m - config_.max_behind_m && q.z() <= config_.max_above_m &&
         -contact.normal.dot(out) >= config_.min_facing_cos;
}

TactileReading TactileModel::measure(std::span<const ContactForce> contacts, const LinkPoses& poses,
                                     NoiseStream& noise) const {
  const Eigen::Isometry3d pose = pad_pose(poses);
  const Eigen::Vector3d out = pose.linear().col(2);
  const std::size_t n = dead_.size();
  std::vector<double> signal(n, 0.0);
  const double half = pad_.pitch_m / 2;
  for (const ContactForce& c : contacts) {
    if (!presses(c.contact, pose)) continue;
    const double load_n = std::max(0.0, -c.force_n.dot(out));  // only pressing into the skin registers
    if (load_n == 0) continue;
    const double a = std::sqrt(2.0 * config_.curvature_radius_m * std::max(0.0, c.contact.depth_m));
    const double sigma = a / 2 + config_.footprint_sigma_m;
    const Eigen::Vector3d q = pose.inverse() * c.contact.position_m;
    for (int i = 0; i < pad_.rows; ++i) {
      const double mx = interval_mass((i - (pad_.rows - 1) / 2.0) * pad_.pitch_m, half, q.x(), sigma);
      for (int j = 0; j < pad_.cols; ++j) {
        const double my = interval_mass((j - (pad_.cols - 1) / 2.0) * pad_.pitch_m, half, q.y(), sigma);
        signal[static_cast<std::size_t>(i) * static_cast<std::size_t>(pad_.cols) + static_cast<std::size_t>(j)] +=
            config_.gain_per_n * load_n * mx * my;
      }
    }
  }
  const double s = config_.noise_scale, spike_p = scaled_probability(config_.spike_probability, s);
  TactileReading reading;
  reading.pad = pad_.id;
  reading.values.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double white = noise.gaussian(config_.noise_sigma * s);
    const bool spike = noise.bernoulli(spike_p);
    const double spike_size = noise.uniform(config_.spike_min, config_.spike_max);
    if (dead_[k]) continue;  // reads 0 (the draws above are made anyway, to keep the stream aligned)
    const double v = std::clamp(baseline_[k] + signal[k] + white + (spike ? spike_size : 0.0), 0.0, config_.saturation);
    reading.values[k] = std::round(v / step_) * step_;
  }
  return reading;
}

}  // namespace contactfuse
