#include "contactfuse/generators/force_torque_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "contactfuse/generators/likelihood_laws.hpp"
#include "geometry/spheres.hpp"

namespace contactfuse {

namespace {

/// Points on the line of action inside the hand's box (Eq. 4.9), and which of them are kept.
struct LineSamples {
  std::vector<double> x, y, z;
  std::vector<char> keep;
  std::size_t kept = 0;
  [[nodiscard]] std::size_t size() const { return x.size(); }
  [[nodiscard]] Eigen::Vector3d point(std::size_t i) const { return {x[i], y[i], z[i]}; }
  void keep_sample(std::size_t i) { keep[i] = 1, ++kept; }
};

/// The hand's union of spheres and the force f on it: the outward normal at a point is the direction
/// from the nearest sphere's centre; with push_only a point is kept where −f lies in the friction cone
/// about that normal (cone_cos = cos friction_cone_rad; π/2: f · outward ≤ 0).
struct HandSurface {
  const SphereCloud& hand;
  const Eigen::Vector3d& f;
  bool push_only;
  double cone_cos;
  [[nodiscard]] kernels::SphereSpans spans() const { return {hand.cx, hand.cy, hand.cz, hand.r}; }
  [[nodiscard]] std::size_t nearest_sphere(const Eigen::Vector3d& p) const {
    std::size_t nearest = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < hand.size(); ++j) {
      const double d = std::hypot(p.x() - hand.cx[j], p.y() - hand.cy[j], p.z() - hand.cz[j]) - hand.r[j];
      if (d < best) best = d, nearest = j;
    }
    return nearest;
  }
  [[nodiscard]] bool pushes(const Eigen::Vector3d& p) const {
    if (!push_only) return true;
    const std::size_t j = nearest_sphere(p);
    const Eigen::Vector3d outward = p - Eigen::Vector3d(hand.cx[j], hand.cy[j], hand.cz[j]);
    return -f.dot(outward) >= cone_cos * f.norm() * outward.norm();
  }
};

/// Eq. 4.9: each family fixes one coordinate of d = p − o and solves the other two from τ = d × f, when
/// its force component is not ~0 (a component under component_floor · |f| would stretch the line
/// across the whole box); the samples inside the box, sample_step_m apart along that coordinate.
LineSamples sample_line_of_action(const Eigen::Vector3d& f, const Eigen::Vector3d& tau, const Eigen::Vector3d& o,
                                  const kernels::Box& box, const ForceTorqueGeneratorConfig& config) {
  LineSamples line;
  const double min_component = config.component_floor * f.norm();
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(f[axis]) < min_component) continue;
    const double lo = box.min[axis] - o[axis], hi = box.max[axis] - o[axis];
    if ((hi - lo) / config.sample_step_m > 1e7)
      throw InputError("force-torque generator: the hand's box needs more than 1e7 samples at sample_step_m");
    for (double s = lo; s <= hi; s += config.sample_step_m) {
      Eigen::Vector3d d;
      d[axis] = s;
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      // From τ = d × f: τ_b = d_axis f_a − d_a f_axis and τ_a = d_b f_axis − d_axis f_b.
      d[a] = (s * f[a] - tau[b]) / f[axis];
      d[b] = (tau[a] + s * f[b]) / f[axis];
      const Eigen::Vector3d p = o + d;
      bool inside = true;
      for (int k = 0; k < 3; ++k) inside &= p[k] >= box.min[k] && p[k] <= box.max[k];
      if (inside) line.x.push_back(p.x()), line.y.push_back(p.y()), line.z.push_back(p.z());
    }
  }
  line.keep.assign(line.size(), 0);
  return line;
}

/// miss_tolerance_m: a line that passes the hand within it but not within surface_tolerance_m (a weak
/// or noisy wrench's line is that far off) meets it at its nearest approach, projected onto the hand.
void keep_nearest_approach(LineSamples& line, const std::vector<double>& distance, const HandSurface& surface,
                           const ForceTorqueGeneratorConfig& config) {
  double closest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < line.size(); ++i)
    if (distance[i] > 0 && distance[i] <= config.miss_tolerance_m && distance[i] < closest &&
        surface.pushes(line.point(i)))
      closest = distance[i];
  for (std::size_t i = 0; std::isfinite(closest) && i < line.size(); ++i) {
    if (!(distance[i] > 0 && distance[i] <= closest + config.sample_step_m * 4 && surface.pushes(line.point(i))))
      continue;
    const std::size_t j = surface.nearest_sphere(line.point(i));
    const Eigen::Vector3d c(surface.hand.cx[j], surface.hand.cy[j], surface.hand.cz[j]);
    const Eigen::Vector3d on = c + surface.hand.r[j] * (line.point(i) - c).normalized();
    line.x[i] = on.x(), line.y[i] = on.y(), line.z[i] = on.z();
    line.keep_sample(i);
  }
}

/// first_entry_only: the first run of kept samples along f (gaps up to entry_gap_m), where the line
/// enters the hand.
void keep_first_entry(LineSamples& line, const Eigen::Vector3d& f, const Eigen::Vector3d& o, double entry_gap_m) {
  const Eigen::Vector3d along = f.normalized();
  std::vector<double> s;
  s.reserve(line.kept);
  for (std::size_t i = 0; i < line.size(); ++i)
    if (line.keep[i]) s.push_back(along.dot(line.point(i) - o));
  std::sort(s.begin(), s.end());
  double end = s.front();
  for (std::size_t k = 1; k < s.size() && s[k] - end <= entry_gap_m; ++k) end = s[k];
  for (std::size_t i = 0; i < line.size(); ++i)
    if (line.keep[i] && along.dot(line.point(i) - o) > end) line.keep[i] = 0, --line.kept;
}

}  // namespace

void ForceTorqueGeneratorConfig::validate() const {
  if (source.empty()) throw InputError("force-torque generator: source must not be empty");
  if (!(std::isfinite(sample_step_m) && sample_step_m >= 1e-6))
    throw InputError("force-torque generator: sample_step_m must be at least 1e-6 m");
  if (!(std::isfinite(surface_tolerance_m) && surface_tolerance_m > 0))
    throw InputError("force-torque generator: surface_tolerance_m must be > 0");
  if (!(std::isfinite(force_noise_floor_n) && force_noise_floor_n > 0))
    throw InputError("force-torque generator: force_noise_floor_n must be > 0 (a zero force has no line of action)");
  if (!std::isfinite(miss_tolerance_m)) throw InputError("force-torque generator: miss_tolerance_m must be finite");
  if (!(std::isfinite(box_margin_m) && box_margin_m >= 0))
    throw InputError("force-torque generator: box_margin_m must be >= 0");
  if (!(std::isfinite(entry_gap_m) && entry_gap_m > 0))
    throw InputError("force-torque generator: entry_gap_m must be finite and > 0");
  if (!(friction_cone_rad > 0 && friction_cone_rad <= std::acos(0.0) + 1e-12))
    throw InputError("force-torque generator: friction_cone_rad must lie in (0, pi/2]");
  if (!(component_floor > 0 && component_floor <= 1.0 / std::sqrt(3.0)))
    throw InputError("force-torque generator: component_floor must lie in (0, 1/√3 = 0.577]");
  bias.validate();
  steady.validate();
}

ForceTorqueGenerator::ForceTorqueGenerator(const RobotModel& robot, const SensorModel& sensors,
                                           ForceTorqueGeneratorConfig config)
    : robot_(robot), sensor_link_(sensors.force_torque_link), config_(std::move(config)),
      hand_mass_kg_(sensors.hand_mass_kg), hand_com_m_(sensors.hand_com_m) {
  if (sensor_link_ < 0) throw ModelError("the sensor model has no force_torque link");
  config_.validate();
  hand_ = config_.hand_links;
  if (hand_.empty()) hand_ = robot.links_in_subtree(sensor_link_);  // everything the sensor carries
  for (const std::string& name : hand_)
    if (robot.link_index(name) < 0) throw ModelError("force-torque generator: no link '" + name + "'");
}

HypothesisCloud ForceTorqueGenerator::generate(const Eigen::Vector3d& force_sensor,
                                               const Eigen::Vector3d& torque_sensor, const LinkPoses& poses,
                                               double t_s) const {
  return line_of_action(contact_wrench(Wrench{force_sensor, torque_sensor}, poses), poses, t_s);
}

Wrench ForceTorqueGenerator::contact_wrench(const Wrench& reading, const LinkPoses& poses) const {
  if (poses.size() != robot_.links().size())
    throw InputError("force-torque generator: link poses do not match the robot");
  if (!reading.force_n.allFinite() || !reading.torque_nm.allFinite()) throw InputError("wrench is NaN or infinite");
  Wrench contact = reading;
  if (hand_mass_kg_) {  // the hand's weight (sensors.yml), in the sensor frame, off the reading
    const Eigen::Isometry3d& sensor = poses.at(static_cast<std::size_t>(sensor_link_));
    const Eigen::Vector3d weight = sensor.linear().transpose() * Eigen::Vector3d(0, 0, -9.81 * *hand_mass_kg_);
    contact.force_n -= weight, contact.torque_nm -= hand_com_m_.cross(weight);
  }
  return contact;
}

HypothesisCloud ForceTorqueGenerator::line_of_action(const Wrench& contact, const LinkPoses& poses, double t_s) const {
  HypothesisCloud cloud;
  cloud.source = config_.source;
  cloud.t_s = t_s;
  if (poses.size() != robot_.links().size())
    throw InputError("force-torque generator: link poses do not match the robot");
  if (!contact.force_n.allFinite() || !contact.torque_nm.allFinite()) throw InputError("wrench is NaN or infinite");

  // The wrench in the root frame, about the sensor origin o: τ = d × f with d = p − o (Eq. 4.8).
  const Eigen::Isometry3d& sensor = poses.at(static_cast<std::size_t>(sensor_link_));
  if (!(contact.force_n.norm() >= config_.force_noise_floor_n)) return cloud;
  const Eigen::Vector3d f = sensor.linear() * contact.force_n;
  // A point contact gives τ ⊥ f. Sensor noise adds a component along f that no contact point explains
  // and that makes the three families of Eq. 4.9 disagree (the seed saw them differ): remove it, and
  // the families describe one line.
  Eigen::Vector3d tau = sensor.linear() * contact.torque_nm;
  tau -= tau.dot(f) / f.squaredNorm() * f;
  const Eigen::Vector3d o = sensor.translation();

  SphereCloud hand;
  robot_.spheres_in_root(poses, hand_, hand);
  const HandSurface surface{hand, f, config_.push_only, std::max(0.0, std::cos(config_.friction_cone_rad))};
  const kernels::Box box = kernels::bounding_box_of_spheres(surface.spans(), config_.box_margin_m);
  if (box.empty()) return cloud;
  LineSamples line = sample_line_of_action(f, tau, o, box, config_);
  // Keep the samples on the hand (Fig. 4.4 right), and with push_only those where f points into it.
  std::vector<double> distance(line.size());
  kernels::signed_distance_to_spheres(surface.spans(), {line.x, line.y, line.z}, distance);
  for (std::size_t i = 0; i < line.size(); ++i)
    if (std::abs(distance[i]) <= config_.surface_tolerance_m && surface.pushes(line.point(i))) line.keep_sample(i);
  if (line.kept == 0 && config_.miss_tolerance_m > config_.surface_tolerance_m)
    keep_nearest_approach(line, distance, surface, config_);
  if (config_.first_entry_only && line.kept > 0) keep_first_entry(line, f, o, config_.entry_gap_m);
  const double share = uniform_share(line.kept);  // Eq. 4.1
  cloud.reserve(line.kept);
  for (std::size_t i = 0; i < line.size(); ++i)
    if (line.keep[i]) cloud.push_back(line.x[i], line.y[i], line.z[i], share, f.x(), f.y(), f.z());
  return cloud;
}

}  // namespace contactfuse
