#include "contactfuse/generators/tactile_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "contactfuse/generators/likelihood_laws.hpp"

namespace contactfuse {

void TactileGeneratorConfig::validate() const {
  if (source.empty()) throw InputError("tactile generator: source must not be empty");
  if (!(std::isfinite(noise_floor) && noise_floor >= 0.0))  // below 0, zero taxels would be contacts
    throw InputError("tactile generator: noise_floor must be finite and >= 0");
  if (!(std::isfinite(floor_sigmas) && floor_sigmas > 0.0))
    throw InputError("tactile generator: floor_sigmas must be finite and > 0");
  if (floor_min_frames < 1) throw InputError("tactile generator: floor_min_frames must be >= 1");
  if (floor_window_frames < floor_min_frames)
    throw InputError("tactile generator: floor_window_frames must be >= floor_min_frames");
  if (!(std::isfinite(tare_max) && tare_max > 0.0))
    throw InputError("tactile generator: tare_max must be finite and > 0");
}

TactileGenerator::TactileGenerator(const RobotModel& robot, const SensorModel& sensors, TactileGeneratorConfig config)
    : sensors_(sensors), links_(robot.links().size()), config_(std::move(config)) {
  config_.validate();
  floors_.resize(sensors_.pads.size());
}

namespace {
/// σ of a pad, pooled over its taxels; the running variance is the population one, so it is scaled by
/// n / (n − 1) for the n frames it holds (Bessel).
double pooled_sigma(const std::vector<double>& variance, int frames, int window) {
  double sum = 0;
  for (const double v : variance) sum += v;
  const double n = std::min(frames, window);
  const double bessel = n > 1 ? n / (n - 1) : 1.0;
  return variance.empty() ? 0.0 : std::sqrt(bessel * sum / static_cast<double>(variance.size()));
}
}  // namespace

std::pair<double, int> TactileGenerator::floor_of(const std::string& pad) const {
  for (std::size_t p = 0; p < sensors_.pads.size(); ++p)
    if (sensors_.pads[p].id == pad) {
      const PadFloor& f = floors_[p];
      if (!config_.estimate_floor) return {config_.noise_floor, f.frames};
      if (f.frames < config_.floor_min_frames) return {std::max(config_.noise_floor, config_.tare_max), f.frames};
      return {std::max(config_.floor_sigmas * pooled_sigma(f.variance, f.frames, config_.floor_window_frames),
                       config_.noise_floor),
              f.frames};
    }
  return {config_.noise_floor, 0};
}

HypothesisCloud TactileGenerator::generate(const std::vector<TactileReading>& readings, const LinkPoses& poses,
                                           double t_s) {
  if (poses.size() != links_) throw InputError("tactile generator: link poses do not match the robot");
  std::vector<const TactilePad*> pads;
  std::vector<std::size_t> pad_index;
  for (const TactileReading& r : readings) {
    const auto it =
        std::find_if(sensors_.pads.begin(), sensors_.pads.end(), [&](const TactilePad& p) { return p.id == r.pad; });
    if (it == sensors_.pads.end()) throw InputError("tactile frame for unknown pad '" + r.pad + "'");
    const std::size_t n = static_cast<std::size_t>(it->rows) * static_cast<std::size_t>(it->cols);
    if (r.values.size() != n)
      throw InputError("pad '" + r.pad + "' has " + std::to_string(n) + " taxels, the frame has " +
                       std::to_string(r.values.size()));
    for (const double v : r.values)
      if (!(std::isfinite(v) && v >= 0.0))
        throw InputError("pad '" + r.pad + "': taxel values must be finite and >= 0");
    pads.push_back(&*it);
    pad_index.push_back(static_cast<std::size_t>(it - sensors_.pads.begin()));
  }
  // Per reading: the baseline of each taxel and the floor above it (estimate_floor), else 0 and noise_floor.
  std::vector<double> floor(readings.size(), config_.noise_floor);
  std::vector<bool> estimated(readings.size(), false);
  for (std::size_t k = 0; k < readings.size(); ++k) {
    const PadFloor& f = floors_[pad_index[k]];
    estimated[k] = config_.estimate_floor && f.frames >= config_.floor_min_frames;
    if (estimated[k])
      floor[k] = std::max(config_.floor_sigmas * pooled_sigma(f.variance, f.frames, config_.floor_window_frames),
                          config_.noise_floor);
    // Warming up: nothing is known of the noise yet, so only a load (tare_max, raw) counts; a fixed
    // 0.05 there put a doubled noise's taxels into the space for the timeout.
    else if (config_.estimate_floor)
      floor[k] = std::max(config_.noise_floor, config_.tare_max);
  }
  const auto excess = [&](std::size_t k, std::size_t taxel) {
    const double v = readings[k].values[taxel];
    return estimated[k] ? v - floors_[pad_index[k]].mean[taxel] : v;
  };
  // The taxels that count: above the floor (§4.3.1: filter first) and, optionally, not alone.
  const auto counts = [&](std::size_t k, int i, int j) {
    const TactilePad& pad = *pads[k];
    const auto above = [&](int a, int b) {
      return a >= 0 && b >= 0 && a < pad.rows && b < pad.cols &&
             excess(k, static_cast<std::size_t>(a) * static_cast<std::size_t>(pad.cols) + static_cast<std::size_t>(b)) >
                 floor[k];
    };
    if (!above(i, j)) return false;
    if (!config_.drop_isolated_taxels) return true;
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj)
        if ((di != 0 || dj != 0) && above(i + di, j + dj)) return true;
    return false;
  };
  double max_value = 0.0;  // Eq. 4.4's normaliser: the frame's largest counted value
  for (std::size_t k = 0; k < readings.size(); ++k)
    for (int i = 0; i < pads[k]->rows; ++i)
      for (int j = 0; j < pads[k]->cols; ++j)
        if (counts(k, i, j))
          max_value =
              std::max(max_value, excess(k, static_cast<std::size_t>(i) * static_cast<std::size_t>(pads[k]->cols) +
                                                static_cast<std::size_t>(j)));
  HypothesisCloud cloud;
  cloud.source = config_.source;
  cloud.t_s = t_s;
  for (std::size_t k = 0; k < readings.size(); ++k) {
    const TactilePad& pad = *pads[k];
    const Eigen::Isometry3d& link = poses.at(static_cast<std::size_t>(pad.link));
    for (int i = 0; i < pad.rows; ++i)
      for (int j = 0; j < pad.cols; ++j) {
        if (!counts(k, i, j)) continue;
        const double v =
            excess(k, static_cast<std::size_t>(i) * static_cast<std::size_t>(pad.cols) + static_cast<std::size_t>(j));
        const Eigen::Vector3d p = link * pad.taxel_in_link(i, j);
        cloud.push_back(p.x(), p.y(), p.z(), value_likelihood(v, max_value));  // Eq. 4.4 / 4.6
      }
  }
  if (config_.estimate_floor) update_floors(readings, pad_index, floor, estimated);
  return cloud;
}

void TactileGenerator::update_floors(const std::vector<TactileReading>& readings,
                                     const std::vector<std::size_t>& pad_index, const std::vector<double>& floor,
                                     const std::vector<bool>& estimated) {
  for (std::size_t k = 0; k < readings.size(); ++k) {
    PadFloor& f = floors_[pad_index[k]];
    const std::vector<double>& values = readings[k].values;
    if (f.mean.size() != values.size())
      f.mean.assign(values.size(), 0.0), f.variance.assign(values.size(), 0.0), f.frames = 0;
    bool contact_free = true;  // no taxel loaded: above its floor, or in a warm-up frame above tare_max
    for (std::size_t i = 0; i < values.size() && contact_free; ++i)
      contact_free = estimated[k] ? values[i] - f.mean[i] <= floor[k] : values[i] <= config_.tare_max;
    if (!contact_free) continue;
    // Running mean and (population) variance over the frames so far, then over a window of them.
    const double n = std::min(f.frames + 1, config_.floor_window_frames);
    for (std::size_t i = 0; i < values.size(); ++i) {
      const double delta = values[i] - f.mean[i];
      f.mean[i] += delta / n;
      f.variance[i] += (delta * (values[i] - f.mean[i]) - f.variance[i]) / n;
    }
    if (f.frames < std::numeric_limits<int>::max()) ++f.frames;
  }
}

}  // namespace contactfuse
