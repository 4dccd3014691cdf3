#include "contactfuse/generators/surface_generators.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <limits>
#include <optional>

#include "contactfuse/generators/likelihood_laws.hpp"
#include "generators/surface_sampler.hpp"

namespace contactfuse {
namespace {

std::vector<int> link_indices(const RobotModel& robot, const std::vector<std::string>& names, const char* who) {
  std::vector<int> out;
  for (const std::string& l : names) {
    const int i = robot.link_index(l);
    if (i < 0) throw ModelError(std::string(who) + ": no link '" + l + "'");
    out.push_back(i);
  }
  return out;
}

/// Samples the surface of the union of the chosen links at `poses` into the cloud.
void surface_of(const SurfaceSampler& sampler, const LinkPoses& poses, const std::vector<int>& selected,
                HypothesisCloud& cloud, double likelihood) {
  std::vector<double> x, y, z;
  sampler.sample(poses, selected, x, y, z);
  cloud.reserve(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) cloud.push_back(x[i], y[i], z[i], likelihood);
}

}  // namespace

void MotionEstimationConfig::validate() const {
  if (source.empty()) throw InputError("motion estimation: source must not be empty");
  if (!(likelihood >= 0.0 && likelihood <= 1.0)) throw InputError("motion estimation: likelihood must lie in [0, 1]");
  if (!(std::isfinite(spacing_m) && spacing_m >= 1e-4))
    throw InputError("motion estimation: spacing_m must be at least 1e-4 m");
  if (!(std::isfinite(min_advance_m) && min_advance_m >= 0))
    throw InputError("motion estimation: min_advance_m must be finite and >= 0");
}

struct MotionEstimationGenerator::Impl {
  const RobotModel& robot;
  MotionEstimationConfig config;
  SurfaceSampler sampler;
  std::optional<JointValues> previous;  // the last joint state, for the one-step prediction
};

namespace {

/// One link's spheres, contiguous in a SphereCloud, and a ball that holds them all: no point is nearer
/// any of their surfaces than it is to the ball (0 inside it).
struct LinkBall {
  std::size_t begin = 0, end = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  [[nodiscard]] double lower_bound(const Eigen::Vector3d& p) const {
    return std::max(0.0, (p - centre).norm() - radius_m);
  }
};

std::vector<LinkBall> link_balls(const SphereCloud& spheres) {
  std::vector<LinkBall> balls;
  for (std::size_t begin = 0; begin < spheres.size();) {
    LinkBall ball{begin, begin};
    while (ball.end < spheres.size() && spheres.link[ball.end] == spheres.link[begin]) {
      ball.centre += Eigen::Vector3d(spheres.cx[ball.end], spheres.cy[ball.end], spheres.cz[ball.end]);
      ++ball.end;
    }
    ball.centre /= static_cast<double>(ball.end - begin);
    for (std::size_t j = begin; j < ball.end; ++j)
      ball.radius_m =
          std::max(ball.radius_m,
                   (Eigen::Vector3d(spheres.cx[j], spheres.cy[j], spheres.cz[j]) - ball.centre).norm() + spheres.r[j]);
    balls.push_back(ball);
    begin = ball.end;
  }
  return balls;
}

/// The sphere whose surface p is nearest (| |p − c| − r | least; on a tie the first in order), as a
/// scan of every sphere finds it. Links whose ball is farther than the nearest surface of the link
/// nearest by ball cannot hold it and are skipped; the slack (far above rounding, far below a
/// sphere) keeps rounding from skipping the sphere the full scan would pick.
std::size_t nearest_surface(const SphereCloud& spheres, const std::vector<LinkBall>& balls, const Eigen::Vector3d& p,
                            std::vector<double>& bounds) {
  constexpr double kSlackM = 1e-9;
  const auto gap = [&](std::size_t j) {
    return std::abs((p - Eigen::Vector3d(spheres.cx[j], spheres.cy[j], spheres.cz[j])).norm() - spheres.r[j]);
  };
  bounds.resize(balls.size());
  std::size_t closest = 0;
  for (std::size_t b = 0; b < balls.size(); ++b) {
    bounds[b] = balls[b].lower_bound(p);
    if (bounds[b] < bounds[closest]) closest = b;
  }
  double bound = std::numeric_limits<double>::infinity();
  for (std::size_t j = balls[closest].begin; j < balls[closest].end; ++j) bound = std::min(bound, gap(j));
  std::size_t best = 0;
  double best_gap = std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b < balls.size(); ++b) {
    if (bounds[b] > bound + kSlackM) continue;
    for (std::size_t j = balls[b].begin; j < balls[b].end; ++j)
      if (const double g = gap(j); g < best_gap) best_gap = g, best = j;
  }
  return best;
}

/// The predicted surface points that advance along their outward normal by at least min_advance_m.
/// A sample lies on the sphere it is nearest the surface of (the union's surface); its normal is that
/// sphere's, its displacement the same body point's motion from `now` to `next` (Eq. 4.13's step).
void leading_surface_of(const SurfaceSampler& sampler, const RobotModel& robot, const MotionEstimationConfig& config,
                        const LinkPoses& now, const LinkPoses& next, HypothesisCloud& cloud) {
  std::vector<double> x, y, z;
  sampler.sample(next, {}, x, y, z);
  SphereCloud spheres;
  robot.spheres_in_root(next, config.links, spheres);
  if (spheres.size() == 0) return;
  const std::vector<LinkBall> balls = link_balls(spheres);
  std::vector<double> bounds;
  const double likelihood = binary_likelihood(config.likelihood);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Eigen::Vector3d p(x[i], y[i], z[i]);
    const std::size_t best = nearest_surface(spheres, balls, p, bounds);
    const Eigen::Vector3d c(spheres.cx[best], spheres.cy[best], spheres.cz[best]);
    const double r = (p - c).norm();
    if (r == 0.0) continue;  // a zero-radius sphere has no direction
    const auto link = static_cast<std::size_t>(spheres.link[best]);
    const Eigen::Vector3d before = now[link] * (next[link].inverse() * p);
    if ((p - before).dot((p - c) / r) >= config.min_advance_m) cloud.push_back(p.x(), p.y(), p.z(), likelihood);
  }
}

}  // namespace

MotionEstimationGenerator::MotionEstimationGenerator(const RobotModel& robot, MotionEstimationConfig config) {
  config.validate();  // before the links and the sampling: a bad config is an InputError, whatever the robot
  SurfaceSampler sampler(robot, link_indices(robot, config.links, "motion estimation"), config.spacing_m);
  impl_ = std::make_unique<Impl>(Impl{robot, std::move(config), std::move(sampler), std::nullopt});
}

MotionEstimationGenerator::~MotionEstimationGenerator() = default;
MotionEstimationGenerator::MotionEstimationGenerator(MotionEstimationGenerator&&) noexcept = default;
MotionEstimationGenerator& MotionEstimationGenerator::operator=(MotionEstimationGenerator&&) noexcept = default;

HypothesisCloud MotionEstimationGenerator::generate(const JointValues& q, double t_s) {
  Impl& m = *impl_;
  HypothesisCloud cloud;
  cloud.source = m.config.source;
  cloud.type = HypothesisType::kSupport;
  cloud.t_s = t_s;
  if (m.previous) {
    JointValues predicted = q;  // Eq. 4.13: q(t+1) = q(t) + (q(t) − q(t−1))
    for (auto& [name, value] : predicted) {
      if (std::find(m.config.held_joints.begin(), m.config.held_joints.end(), name) != m.config.held_joints.end())
        continue;
      if (const auto it = m.previous->find(name); it != m.previous->end()) value += value - it->second;
    }
    const LinkPoses next = m.robot.forward_kinematics(predicted);
    if (!m.config.leading_only) {
      surface_of(m.sampler, next, {}, cloud, binary_likelihood(m.config.likelihood));
    } else {
      leading_surface_of(m.sampler, m.robot, m.config, m.robot.forward_kinematics(q), next, cloud);
    }
  }
  m.previous = q;
  return cloud;
}

void FingerPoseConfig::validate() const {
  if (source.empty()) throw InputError("finger pose: source must not be empty");
  // Below 0 every joint would always count as deflected.
  if (!(std::isfinite(threshold_rad) && threshold_rad >= 0))
    throw InputError("finger pose: threshold_rad must be finite and >= 0");
  if (!(std::isfinite(spacing_m) && spacing_m >= 1e-4))
    throw InputError("finger pose: spacing_m must be at least 1e-4 m");
}

struct FingerPoseGenerator::Impl {
  const RobotModel& robot;
  std::vector<int> joints;  // the compliant joints, indices into robot.joints()
  FingerPoseConfig config;
  SurfaceSampler sampler;  // every link a compliant joint moves
  std::map<int, double> reference;  // joint → the value a deviation is measured from (follows commands)
};

FingerPoseGenerator::FingerPoseGenerator(const RobotModel& robot, std::vector<int> compliant_joints,
                                         FingerPoseConfig config) {
  config.validate();  // before the joints: a bad config is an InputError, whatever the robot
  std::vector<int> fingers;  // every link a compliant joint moves
  for (const int j : compliant_joints) {
    if (j < 0 || static_cast<std::size_t>(j) >= robot.joints().size())
      throw ModelError("finger pose: joint index out of range");
    const auto below = link_indices(robot, robot.links_moved_by(j), "finger pose");  // a mimic-coupled finger too
    fingers.insert(fingers.end(), below.begin(), below.end());
  }
  SurfaceSampler sampler(robot, std::move(fingers), config.spacing_m);
  impl_ = std::make_unique<Impl>(Impl{robot, std::move(compliant_joints), std::move(config), std::move(sampler), {}});
}

FingerPoseGenerator::~FingerPoseGenerator() = default;
FingerPoseGenerator::FingerPoseGenerator(FingerPoseGenerator&&) noexcept = default;
FingerPoseGenerator& FingerPoseGenerator::operator=(FingerPoseGenerator&&) noexcept = default;

HypothesisCloud FingerPoseGenerator::generate(const JointValues& q, bool actuated, double t_s) {
  Impl& m = *impl_;
  HypothesisCloud cloud;
  cloud.source = m.config.source;
  cloud.t_s = t_s;
  std::vector<int> deflected;
  for (const int j : m.joints) {
    const auto it = q.find(m.robot.joints()[static_cast<std::size_t>(j)].name);
    if (it == q.end() || !std::isfinite(it->second)) continue;
    if (actuated || !m.reference.count(j)) {
      m.reference[j] = it->second;  // the hand moves by command: follow it
      continue;
    }
    if (std::abs(it->second - m.reference[j]) > m.config.threshold_rad) {
      // A contact that pushes a finger pushes the finger coupled to it (<mimic>) as well.
      const auto below = link_indices(m.robot, m.robot.links_moved_by(j), "finger pose");
      deflected.insert(deflected.end(), below.begin(), below.end());
    }
  }
  if (deflected.empty()) return cloud;
  std::sort(deflected.begin(), deflected.end());  // nested compliant joints name a link twice
  deflected.erase(std::unique(deflected.begin(), deflected.end()), deflected.end());
  surface_of(m.sampler, m.robot.forward_kinematics(q), deflected, cloud, 0.0);
  const double share = uniform_share(cloud.size());  // single-contact: Eq. 4.1
  for (double& p : cloud.likelihood) p = share;
  return cloud;
}

void NullBoxConfig::validate() const {
  if (source.empty()) throw InputError("null generator: source must not be empty");
  // The floor of every surface spacing; a GeneratorSet also uses it as the swept voxels' edge.
  if (!(std::isfinite(spacing_m) && spacing_m >= 1e-4))
    throw InputError("null generator: spacing_m must be at least 1e-4 m");
}

std::size_t null_box_samples(const std::vector<NullBox>& boxes, double spacing_m) {
  double total = 0;
  for (const NullBox& b : boxes) {
    if (!(b.min_m.array() <= b.max_m.array()).all()) throw InputError("null box with min above max");
    if (!b.min_m.allFinite() || !b.max_m.allFinite()) throw InputError("null box corners must be finite");
    const Eigen::Vector3d cells = ((b.max_m - b.min_m) / spacing_m).array().ceil().max(1.0);
    if (cells.maxCoeff() > 1e4) throw InputError("null box needs more than 1e4 samples along an edge at its spacing");
    total += cells.prod();
  }
  // One bound on all the boxes together: 200 boxes each under a per-box bound took 5.4 GB.
  if (total > kMaxNullBoxSamples)
    throw InputError("the null boxes need " + std::to_string(static_cast<long long>(total)) + " samples at spacing_m " +
                     std::to_string(spacing_m) + "; at most 1e7 together");
  return static_cast<std::size_t>(total);
}

HypothesisCloud null_box_cloud(const std::vector<NullBox>& boxes, double t_s, const NullBoxConfig& config) {
  config.validate();
  const std::size_t samples = null_box_samples(boxes, config.spacing_m);
  HypothesisCloud cloud;
  cloud.source = config.source;
  cloud.type = HypothesisType::kNull;
  cloud.t_s = t_s;
  const double s = config.spacing_m;
  cloud.reserve(samples);
  for (const NullBox& b : boxes) {
    for (double x = b.min_m.x() + s / 2; x < b.max_m.x(); x += s)
      for (double y = b.min_m.y() + s / 2; y < b.max_m.y(); y += s)
        for (double z = b.min_m.z() + s / 2; z < b.max_m.z(); z += s) cloud.push_back(x, y, z, 1.0);
  }
  return cloud;
}

}  // namespace contactfuse
