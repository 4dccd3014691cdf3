#include "contactfuse/generators/simulator_generator.hpp"

#include <cmath>
#include <random>

#include "contactfuse/generators/likelihood_laws.hpp"
#include "generators/surface_sampler.hpp"

namespace contactfuse {
namespace {

/// A standard normal deviate by Box–Muller from two 53-bit uniforms in (0, 1].
double standard_normal(std::mt19937_64& rng) {
  const auto uniform = [&rng] { return (static_cast<double>(rng() >> 11) + 1.0) * 0x1.0p-53; };
  const double u = uniform(), v = uniform();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * v);
}

}  // namespace

void SimulatorGeneratorConfig::validate() const {
  if (source.empty()) throw InputError("simulator generator: source must not be empty");
  if (!(likelihood >= 0.0 && likelihood <= 1.0)) throw InputError("simulator generator: likelihood must lie in [0, 1]");
  if (!(std::isfinite(spacing_m) && spacing_m >= 1e-4))
    throw InputError("simulator generator: spacing_m must be at least 1e-4 m");
  if (!(std::isfinite(contact_tolerance_m) && contact_tolerance_m > 0))
    throw InputError("simulator generator: contact_tolerance_m must be > 0");
  if (!(std::isfinite(pose_noise_m) && pose_noise_m >= 0))
    throw InputError("simulator generator: pose_noise_m must be >= 0");
  refine.validate();
}

struct SimulatorGenerator::Impl {
  const RobotModel& robot;
  SimulatorGeneratorConfig config;
  SurfaceSampler sampler;  // the chosen links' surface samples
  Scene object;  // at the identity: the robot's samples are moved into the object frame instead
  std::mt19937_64 rng;  // the pose noise, seeded by config.noise_seed
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();  // object frame: refined = given pose · correction
  bool has_correction = false;  // a refinement was accepted
  ObjectPoseRefinement refinement;
  Eigen::Isometry3d last_pose = Eigen::Isometry3d::Identity();
};

SimulatorGenerator::SimulatorGenerator(const RobotModel& robot, const TriangleMesh& object,
                                       SimulatorGeneratorConfig config) {
  config.validate();  // first: a bad config is an InputError, whatever the mesh and the robot
  Scene scene;
  scene.add_mesh("object", object, Eigen::Isometry3d::Identity());
  scene.commit();
  std::vector<int> links;
  for (const std::string& l : config.links) {
    links.push_back(robot.link_index(l));
    if (links.back() < 0) throw ModelError("simulator generator: no link '" + l + "'");
  }
  SurfaceSampler sampler(robot, std::move(links), config.spacing_m);
  const std::uint64_t seed = config.noise_seed;
  impl_ = std::make_unique<Impl>(Impl{robot,
                                      std::move(config),
                                      std::move(sampler),
                                      std::move(scene),
                                      std::mt19937_64(seed),
                                      Eigen::Isometry3d::Identity(),
                                      false,
                                      {},
                                      Eigen::Isometry3d::Identity()});
}

SimulatorGenerator::~SimulatorGenerator() = default;
SimulatorGenerator::SimulatorGenerator(SimulatorGenerator&&) noexcept = default;
SimulatorGenerator& SimulatorGenerator::operator=(SimulatorGenerator&&) noexcept = default;

const ObjectPoseRefinement& SimulatorGenerator::last_refinement() const { return impl_->refinement; }
const Eigen::Isometry3d& SimulatorGenerator::last_pose() const { return impl_->last_pose; }

HypothesisCloud SimulatorGenerator::generate(const LinkPoses& poses, const Eigen::Isometry3d& object_pose, double t_s,
                                             const PointCloudSoA* object_cloud_root) {
  Impl& m = *impl_;
  HypothesisCloud cloud;
  cloud.source = m.config.source;
  cloud.type = HypothesisType::kSupport;
  cloud.t_s = t_s;
  Eigen::Isometry3d perceived = object_pose;
  if (m.config.pose_noise_m > 0.0) {
    // One axis after another (the order of function arguments is unspecified), each by Box–Muller
    // from the engine's exactly specified output (std::normal_distribution differs between standard
    // libraries), so a seed gives the same noise with any compiler.
    Eigen::Vector3d offset;
    for (int axis = 0; axis < 3; ++axis) offset[axis] = m.config.pose_noise_m * standard_normal(m.rng);
    perceived.translation() += offset;
  }
  // The correction is kept relative to the pose as given (before pose_noise_m): the refinement is
  // what removes the perception error that noise stands for, so a fresh draw must not undo it.
  if (m.config.refine.enabled && object_cloud_root != nullptr) {
    // From the last correction: the object moves little between clouds, and the search is shorter.
    const Eigen::Isometry3d start = m.has_correction ? object_pose * m.correction : perceived;
    m.refinement = refine_object_pose(m.object, *object_cloud_root, start, m.config.refine);
    if (m.refinement.accepted) m.correction = object_pose.inverse() * m.refinement.pose, m.has_correction = true;
  }
  if (m.has_correction) perceived = object_pose * m.correction;
  m.last_pose = perceived;
  std::vector<double> x, y, z;
  m.sampler.sample(poses, {}, x, y, z);
  // Into the object frame, where the mesh was built once.
  const Eigen::Isometry3d to_object = perceived.inverse();
  std::vector<double> ox(x.size()), oy(x.size()), oz(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Eigen::Vector3d p = to_object * Eigen::Vector3d(x[i], y[i], z[i]);
    ox[i] = p.x(), oy[i] = p.y(), oz[i] = p.z();
  }
  ClosestPoints near;
  m.object.closest_points(ox, oy, oz, m.config.contact_tolerance_m, near);
  const double p = binary_likelihood(m.config.likelihood);
  for (std::size_t i = 0; i < x.size(); ++i)
    if (near.geometry[i] >= 0) cloud.push_back(x[i], y[i], z[i], p);
  return cloud;
}

}  // namespace contactfuse
