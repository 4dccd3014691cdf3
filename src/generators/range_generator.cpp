#include "contactfuse/generators/range_generator.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include "contactfuse/generators/likelihood_laws.hpp"
#include "core/morton_grid.hpp"
#include "blocking.hpp"
#include "generators/point_clusters.hpp"
#include "generators/serial_kdtree.hpp"
#include "geometry/spheres.hpp"
#include "grid/morton.hpp"
#include "util/enum_table.hpp"
#include "util/pcl_console.hpp"
#include "util/text_format.hpp"

namespace contactfuse {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const PointCloudSoA& c, const Eigen::Vector3d& origin) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  out->points.reserve(c.size());
  for (std::size_t i = 0; i < c.size(); ++i)  // centred in double before the float cast
    out->points.emplace_back(static_cast<float>(c.x[i] - origin.x()), static_cast<float>(c.y[i] - origin.y()),
                             static_cast<float>(c.z[i] - origin.z()));
  out->width = static_cast<std::uint32_t>(out->points.size());
  out->height = 1;
  return out;
}

/// Below this many points a cloud gives ICP too little to register (a warning, not an error).
constexpr std::size_t kFewestIcpPoints = 10;

void check_cloud(const PointCloudSoA& c) {
  if (c.size() == 0) throw InputError("object point cloud is empty");
  if (c.y.size() != c.size() || c.z.size() != c.size())
    throw InputError("object point cloud: x, y, z differ in length");
  for (std::size_t i = 0; i < c.size(); ++i)
    if (!std::isfinite(c.x[i]) || !std::isfinite(c.y[i]) || !std::isfinite(c.z[i]))
      throw InputError("object point " + std::to_string(i) + " is NaN or infinite");
}

/// The object's points: the cloud's largest component (cloud_cluster_gap_m, widened to the cloud's
/// point spacing when the gap shatters it), with a warning for each way the cloud was cut short.
PointCloudSoA object_points(const PointCloudSoA& all, std::optional<double> table_m, double clearance_m, double gap_m,
                            std::vector<std::string>& warnings) {
  PointCloudSoA above;  // off the table first: the cluster cut must not join the object through it
  const bool clear_table = table_m && clearance_m > 0;
  if (clear_table) {
    for (std::size_t i = 0; i < all.size(); ++i)
      if (all.z[i] > *table_m + clearance_m)
        above.x.push_back(all.x[i]), above.y.push_back(all.y[i]), above.z.push_back(all.z[i]);
  }
  const PointCloudSoA& input = clear_table ? above : all;
  if (input.size() == 0) return {};  // all on the table: the caller says so
  PointCloudSoA object;
  const ClusterGap gap = cluster_gap_for(input, gap_m, object);
  const auto cm = [](double m) {  // to 0.1 mm: the message is for people
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", 100 * m);
    std::string s = text;
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
    return s;
  };
  if (gap.widened)
    warnings.push_back("range generator: the object points lie " + cm(gap.spacing_m) +
                       " cm apart (median), beyond cloud_cluster_gap_m " + cm(gap_m) + " cm: joined at " +
                       cm(gap.gap_m) + " cm instead (a sparse or subsampled cloud)");
  if (object.size() < input.size() / 2)
    warnings.push_back("range generator: only " + std::to_string(object.size()) + " of " +
                       std::to_string(input.size()) +
                       " object points form the largest piece: the cloud holds several objects or is not segmented "
                       "(docs/sensor_log.md, points)");
  if (object.size() < kFewestIcpPoints)
    warnings.push_back("range generator: " + std::to_string(object.size()) +
                       " object points are too few to track the object (ICP "
                       "wants at least " +
                       std::to_string(kFewestIcpPoints) + "): motion may be missed");
  return object;
}

/// Eq. 4.11 for a binary voxel state: P(c|z) = P(c) P(z|c) / (P(c) P(z|c) + (1 − P(c)) (1 − P(z|c))).
/// P(z|c) = 0 gives 0 for every prior, 1 included (the robot is there: the voxel is free), where the
/// formula itself would be 0 / 0. For P(z|c) in (0, 1) the denominator is never 0.
double bayes_update(double prior, double sensor) {
  if (sensor == 0.0) return 0.0;
  return prior * sensor / (prior * sensor + (1.0 - prior) * (1.0 - sensor));
}

constexpr EnumName<MotionReference> kReferences[] = {{MotionReference::kPrevious, "previous"},
                                                     {MotionReference::kAnchor, "anchor"}};

}  // namespace

const char* motion_reference_name(MotionReference r) { return name_of(kReferences, r); }
bool parse_motion_reference(const std::string& text, MotionReference& out) { return value_of(kReferences, text, out); }

namespace {
/// Whether a sphere centre moved by min_m or more between two clouds of the same spheres. With no
/// cloud before (the first frame after the first view) nothing says the robot was still: it moved.
bool robot_moved(const SphereCloud& before, const SphereCloud& now, double min_m) {
  if (before.size() != now.size()) return true;
  for (std::size_t k = 0; k < now.size(); ++k)
    if (std::hypot(now.cx[k] - before.cx[k], now.cy[k] - before.cy[k], now.cz[k] - before.cz[k]) >= min_m) return true;
  return false;
}
}  // namespace

struct RangeGenerator::Impl {
  const RobotModel& robot;
  const Scene& scene;
  RangeGeneratorConfig config;
  MortonGrid ogm;  // OGM voxels at ogm_voxel_m, slots in ascending code order
  std::vector<double> probability;  // per slot
  std::vector<double> cx, cy, cz;  // voxel centres per slot (built once: the OGM never grows)
  std::vector<kernels::SurfaceClass> where;  // scratch for the virtual sensor, reused frame to frame
  PointCloudSoA reference;  // step 3's reference cloud (the previous or the anchor cloud)
  // The OGM's rigid pose: where its voxels are now, as a transform of where they were built. The
  // identity unless ogm_follows_object; `reference_pose` is its value when `reference` was taken.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity(), reference_pose = Eigen::Isometry3d::Identity();
  Eigen::Matrix4f guess = Eigen::Matrix4f::Identity();  // the last ICP result against `reference`
  bool moved = false;
  // hold_contact: the voxels (slots) of the last motion's hypotheses and their shares.
  std::vector<std::size_t> latched{};
  std::vector<double> latched_share{};
  std::vector<std::uint8_t> is_latched{};  // per slot
  std::vector<std::string> warnings{};  // of the last call
  // robot_motion_window_s: the robot's spheres at the previous cloud, and when it last moved.
  SphereCloud last_spheres{};
  double robot_moved_t_s = -std::numeric_limits<double>::infinity();

  bool code_of(const Eigen::Vector3d& p, std::uint64_t& code) const { return ogm.code_of(p, code); }

  /// Step 3's answer: ICP of `object` onto the reference cloud, in coordinates centred at `origin`.
  struct Registration {
    Eigen::Matrix4f transform = Eigen::Matrix4f::Identity();
    bool converged = false;
  };
  [[nodiscard]] Registration register_onto_reference(const PointCloudSoA& object, const Eigen::Vector3d& origin) const;
  /// Step 2, Eq. 4.10–4.11 on every OGM voxel against the spheres (in the OGM's frame); the voxels the
  /// robot's surface meets after a motion with P(c) ≥ occupied_threshold, in slot order.
  [[nodiscard]] std::vector<std::size_t> sense_contact(const SphereCloud& spheres);
  /// Step 4's shares of those voxels: 1/n (the seed), or Eq. 4.5 then Eq. 4.1 (share_lambda_m).
  [[nodiscard]] std::vector<double> shares_of(const std::vector<std::size_t>& touching,
                                              const SphereCloud& spheres) const;
  /// hold_contact: a motion's hypotheses latched; on a still frame, the latched voxels the robot still
  /// meets replace `touching` and `share` (shares renormalised), or the latch is let go.
  void hold_contact(std::vector<std::size_t>& touching, std::vector<double>& share);
};

RangeGenerator::Impl::Registration RangeGenerator::Impl::register_onto_reference(const PointCloudSoA& object,
                                                                                 const Eigen::Vector3d& origin) const {
  const bool anchored = config.motion_reference == MotionReference::kAnchor;
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  icp.setSearchMethodTarget(std::make_shared<SerialKdTree>());  // PCL's answers, no OpenMP region a query
  icp.setInputSource(to_pcl(object, origin));
  icp.setInputTarget(to_pcl(reference, origin));
  icp.setMaximumIterations(config.icp_max_iterations);
  icp.setMaxCorrespondenceDistance(config.icp_max_correspondence_m);
  icp.setTransformationEpsilon(config.icp_transformation_epsilon_m2);
  icp.setTransformationRotationEpsilon(config.icp_rotation_epsilon);
  icp.setEuclideanFitnessEpsilon(config.icp_fitness_epsilon);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  icp.align(aligned, anchored ? guess : Eigen::Matrix4f::Identity());  // against the anchor, start from the last answer
  return {icp.getFinalTransformation(), icp.hasConverged()};
}

std::vector<std::size_t> RangeGenerator::Impl::sense_contact(const SphereCloud& spheres) {
  // Eq. 4.10's three cases; the voxels are in Morton order, so the kernel's pruning works well.
  kernels::classify_against_spheres({spheres.cx, spheres.cy, spheres.cz, spheres.r}, {cx, cy, cz},
                                    config.surface_tolerance_m, where);
  std::vector<std::size_t> touching;
  for (std::size_t i = 0; i < ogm.size(); ++i) {
    const bool inside = where[i] == kernels::SurfaceClass::kInside,
               surface = where[i] == kernels::SurfaceClass::kSurface;
    if (!(inside || surface)) continue;  // outside: P(z|c) = 0.5 changes nothing
    if (!moved && is_latched[i]) continue;  // hold_contact: the held contact's voxels keep their belief
    if (!moved) {  // the robot is there and nothing moved: free (seed: P(z|c) = 0 inside and on the surface)
      probability[i] = bayes_update(probability[i], inside ? config.sensor_still : config.sensor_still_surface);
    } else if (inside) {
      probability[i] = bayes_update(probability[i], config.sensor_inside);
    } else {
      probability[i] = bayes_update(probability[i], config.sensor_surface);
      if (probability[i] >= config.occupied_threshold) touching.push_back(i);
    }
  }
  return touching;
}

std::vector<double> RangeGenerator::Impl::shares_of(const std::vector<std::size_t>& touching,
                                                    const SphereCloud& spheres) const {
  std::vector<double> share(touching.size(), uniform_share(touching.size()));
  if (config.share_lambda_m > 0 && !touching.empty()) {  // Eq. 4.5 on the distance outside the robot, then Eq. 4.1
    std::vector<double> px, py, pz, d(touching.size());
    for (const std::size_t i : touching) px.push_back(cx[i]), py.push_back(cy[i]), pz.push_back(cz[i]);
    kernels::signed_distance_to_spheres({spheres.cx, spheres.cy, spheres.cz, spheres.r}, {px, py, pz}, d);
    double sum = 0;
    for (std::size_t k = 0; k < d.size(); ++k)
      sum += share[k] = distance_likelihood(std::max(d[k], 0.0), config.share_lambda_m);
    for (double& w : share) w /= sum;  // sum ≥ the largest weight > 0
  }
  return share;
}

void RangeGenerator::Impl::hold_contact(std::vector<std::size_t>& touching, std::vector<double>& share) {
  if (moved) {  // latch this motion's hypotheses
    for (const std::size_t i : latched) is_latched[i] = 0;
    latched = touching, latched_share = share;
    for (const std::size_t i : latched) is_latched[i] = 1;
    return;
  }
  if (latched.empty()) return;
  std::vector<std::size_t> kept;  // still: the latched voxels the robot still meets
  std::vector<double> kept_share;
  double sum = 0;
  for (std::size_t k = 0; k < latched.size(); ++k) {
    const std::size_t i = latched[k];
    if (where[i] == kernels::SurfaceClass::kOutside) continue;
    kept.push_back(i), kept_share.push_back(latched_share[k]), sum += latched_share[k];
  }
  if (kept.empty() || !(sum > 0)) {  // the robot let go: so does the latch
    for (const std::size_t i : latched) is_latched[i] = 0;
    latched.clear(), latched_share.clear();
  } else {
    touching = std::move(kept), share = std::move(kept_share);
    for (double& w : share) w /= sum;  // Eq. 4.1 over what is held
  }
}

void RangeGeneratorConfig::validate() const {
  const auto fail = [](const std::string& what) { throw InputError("range generator: " + what); };
  if (source.empty()) fail("source must not be empty");
  for (const auto& [name, v] : {std::pair{"ogm_voxel_m", ogm_voxel_m},
                                {"surface_tolerance_m", surface_tolerance_m},
                                {"max_occlusion_m", max_occlusion_m}})
    if (!(std::isfinite(v) && v > 0)) fail(std::string(name) + " must be finite and > 0");
  if (!(std::isfinite(motion_translation_m) && motion_translation_m >= 0))
    fail("motion_translation_m must be finite and >= 0");
  if (!(std::isfinite(motion_rotation_rad) && motion_rotation_rad >= 0))
    fail("motion_rotation_rad must be finite and >= 0");
  if (!(occupied_threshold >= 0.0 && occupied_threshold <= 1.0)) fail("occupied_threshold must lie in [0, 1]");
  // Above one voxel a ray skips voxels it crosses; below 1/100 it visits each a hundred times for nothing.
  if (!(ogm_ray_step_voxels >= 0.01 && ogm_ray_step_voxels <= 1.0)) fail("ogm_ray_step_voxels must lie in [0.01, 1]");
  // Refused here, not after a first frame of minutes: a finer grid makes every occlusion ray
  // max_occlusion_m / (ogm_ray_step_voxels · ogm_voxel_m) samples long (500 at the defaults).
  if (ogm_voxel_m < 1e-4) fail("ogm_voxel_m must be at least 1e-4 m (0.1 mm; the seed's is 1 mm)");
  if (max_occlusion_m / (ogm_ray_step_voxels * ogm_voxel_m) > 1e5)
    fail("max_occlusion_m / (ogm_ray_step_voxels * ogm_voxel_m) is " +
         std::to_string(static_cast<long long>(max_occlusion_m / (ogm_ray_step_voxels * ogm_voxel_m))) +
         " samples a ray; at most 1e5 (500 at the defaults)");
  if (!(ogm_seen_prior >= 0.0 && ogm_seen_prior <= 1.0)) fail("ogm_seen_prior must lie in [0, 1]");
  if (!(ogm_occluded_prior >= 0.0 && ogm_occluded_prior <= 1.0)) fail("ogm_occluded_prior must lie in [0, 1]");
  if (ogm_max_voxels < 1 || ogm_max_voxels > (std::size_t{1} << 32)) fail("ogm_max_voxels must lie in [1, 2^32]");
  // P(z|c) = 1 would make Eq. 4.11 0 / 0 for a voxel of P(c) = 0.
  for (const auto& [name, p] : {std::pair{"sensor_inside", sensor_inside},
                                {"sensor_surface", sensor_surface},
                                {"sensor_still", sensor_still},
                                {"sensor_still_surface", sensor_still_surface}})
    if (!(p >= 0.0 && p < 1.0)) fail(std::string(name) + " must lie in [0, 1)");
  if (motion_reference != MotionReference::kPrevious && motion_reference != MotionReference::kAnchor)
    fail("motion_reference must be previous or anchor");
  if (!(std::isfinite(share_lambda_m) && share_lambda_m >= 0)) fail("share_lambda_m must be finite and >= 0");
  if (!(std::isfinite(table_clearance_m) && table_clearance_m >= 0)) fail("table_clearance_m must be finite and >= 0");
  if (!(std::isfinite(cloud_cluster_gap_m) && cloud_cluster_gap_m >= 0))
    fail("cloud_cluster_gap_m must be finite and >= 0");
  if (!(icp_max_iterations >= 1 && icp_max_iterations <= 10000))  // a bound so that a typo cannot stall a frame
    fail("icp_max_iterations must lie in [1, 10000]");
  if (!(std::isfinite(icp_max_correspondence_m) && icp_max_correspondence_m > 0))
    fail("icp_max_correspondence_m must be finite and > 0");
  if (!(std::isfinite(icp_transformation_epsilon_m2) && icp_transformation_epsilon_m2 >= 0))
    fail("icp_transformation_epsilon_m2 must be finite and >= 0");
  if (!(icp_rotation_epsilon >= 0.0 && icp_rotation_epsilon <= 1.0)) fail("icp_rotation_epsilon must lie in [0, 1]");
  if (!std::isfinite(robot_motion_window_s)) fail("robot_motion_window_s must be finite");
  if (!(std::isfinite(robot_motion_min_m) && robot_motion_min_m >= 0))
    fail("robot_motion_min_m must be finite and >= 0");
  if (!(std::isfinite(icp_fitness_epsilon) && icp_fitness_epsilon >= 0))
    fail("icp_fitness_epsilon must be finite and >= 0");
}

RangeGenerator::RangeGenerator(const RobotModel& robot, const Scene& scene, const RangeGeneratorConfig& config)
    : impl_(
          std::make_unique<Impl>(Impl{robot, scene, config, MortonGrid(config.ogm_voxel_m), {}, {}, {}, {}, {}, {}})) {
  const RangeGeneratorConfig& c = impl_->config;
  c.validate();
  silence_pcl_console();  // ICP's "not enough correspondences" would go to stderr bare, a line a frame
  for (const std::string& l : c.links)
    if (robot.link_index(l) < 0) throw ModelError("range generator: no link '" + l + "'");
}
RangeGenerator::~RangeGenerator() = default;

namespace {

/// Step 1's voxels: for each object point, its own voxel (seen) and the voxels its ray passes behind
/// it, sampled every ogm_ray_step_voxels up to the scene hit (occluded). Returns each voxel once, in
/// ascending code order, as code << 1 | occluded (seen wins where both meet).
///
/// Rays run in parallel chunks; each chunk drops the repeats along a ray (a step of half a voxel meets
/// most voxels twice) and sorts and dedupes its own voxels, so memory follows the distinct voxels of a
/// chunk, not every sample of every ray (a 227k-point view sampled 100 M of them: 1.6 GB of pairs).
/// The chunks' voxels are then sorted together and deduped once more. The result is a set: the
/// same for any chunking and thread count.
std::vector<std::uint64_t> ogm_voxels_of_rays(const MortonGrid& grid, const RangeGeneratorConfig& config,
                                              const PointCloudSoA& object, std::array<std::span<const double>, 3> d,
                                              std::span<const double> hit_t) {
  const std::size_t n = object.size();
  const double v = config.ogm_voxel_m, step = config.ogm_ray_step_voxels * v;
  const std::size_t chunks = (n + kernels::kOgmRaysPerChunk - 1) / kernels::kOgmRaysPerChunk;
  std::vector<std::vector<std::uint64_t>> found(chunks);
  // The OGM's bound. The chunks' own distinct voxels add up to at least the distinct voxels of all:
  // past twice the bound (a voxel in more than two chunks' rays is rare) the chunks stop before they
  // take the memory; otherwise the exact count decides, once the chunks are merged.
  std::atomic<std::size_t> kept{0};
  const std::size_t stop_at = 2 * config.ogm_max_voxels;
  const auto too_many = [&] {
    return InputError("the first view (" + std::to_string(n) + " rays) would make more than " +
                      std::to_string(config.ogm_max_voxels) +
                      " OGM voxels (generators.range.ogm_max_voxels, about 115 bytes " +
                      "each); give a coarser ogm_voxel_m or a shorter max_occlusion_m");
  };
  const auto unique_voxels = [](std::vector<std::uint64_t>& keys) {  // sorted: seen (bit 0 clear) first
    keys.erase(std::unique(keys.begin(), keys.end(), [](std::uint64_t a, std::uint64_t b) { return a >> 1 == b >> 1; }),
               keys.end());
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c < r.end(); ++c) {
      if (kept.load() > stop_at) break;  // over the bound already: no more memory for this view
      std::vector<std::uint64_t>& keys = found[c];
      for (std::size_t i = c * kernels::kOgmRaysPerChunk; i < std::min(n, (c + 1) * kernels::kOgmRaysPerChunk); ++i) {
        const Eigen::Vector3d p(object.x[i], object.y[i], object.z[i]), dir(d[0][i], d[1][i], d[2][i]);
        std::uint64_t code, last = kernels::kNoMortonCode;
        if (grid.code_of(p, code)) keys.push_back(code << 1), last = code;
        const double reach =
            std::min(std::isfinite(hit_t[i]) ? hit_t[i] + v : config.max_occlusion_m, config.max_occlusion_m);
        for (double s = v; s < reach; s += step)
          if (grid.code_of(p + s * dir, code) && code != last) keys.push_back(code << 1 | 1), last = code;
      }
      std::sort(keys.begin(), keys.end());
      unique_voxels(keys);
      keys.shrink_to_fit();
      if (kept.fetch_add(keys.size()) + keys.size() > stop_at) break;
    }
  });
  std::size_t total = 0;
  for (const auto& f : found) total += f.size();
  if (kept.load() > stop_at) throw too_many();
  std::vector<std::uint64_t> all;
  all.reserve(total);
  for (auto& f : found) {
    all.insert(all.end(), f.begin(), f.end());
    std::vector<std::uint64_t>().swap(f);
  }
  tbb::parallel_sort(all.begin(), all.end());
  unique_voxels(all);
  if (all.size() > config.ogm_max_voxels) throw too_many();
  return all;
}

/// The rays' points in Morton order of their OGM voxels (ties by index), all of them or the first of
/// each voxel (points off the grid kept as they are). The OGM is a set, the same for any order; in
/// this order each chunk of rays covers one compact region, so the chunks' own voxels overlap little
/// and the ogm_max_voxels guard on their sum stays near the true count. The same for any thread count.
PointCloudSoA rays_in_voxel_order(const MortonGrid& grid, const PointCloudSoA& c, bool one_per_voxel) {
  const std::size_t n = c.size();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 8192), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      std::uint64_t code;
      if (!grid.code_of(Eigen::Vector3d(c.x[i], c.y[i], c.z[i]), code)) code = kernels::kNoMortonCode;
      keyed[i] = {code, static_cast<std::uint32_t>(i)};
    }
  });
  tbb::parallel_sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> kept;
  for (std::size_t i = 0; i < n; ++i)
    if (!one_per_voxel || i == 0 || keyed[i].first != keyed[i - 1].first || keyed[i].first == kernels::kNoMortonCode)
      kept.push_back(keyed[i].second);
  PointCloudSoA out;
  out.x.reserve(kept.size()), out.y.reserve(kept.size()), out.z.reserve(kept.size());
  for (const std::uint32_t i : kept) out.x.push_back(c.x[i]), out.y.push_back(c.y[i]), out.z.push_back(c.z[i]);
  return out;
}

}  // namespace

void RangeGenerator::initialize(const Eigen::Vector3d& camera, const PointCloudSoA& input) {
  Impl& m = *impl_;
  check_cloud(input);
  m.warnings.clear();
  const PointCloudSoA object = object_points(input, m.scene.table_height_m(), m.config.table_clearance_m,
                                             m.config.cloud_cluster_gap_m, m.warnings);
  if (object.size() == 0) {  // all on the table (or the hand hides the object): no OGM from this view
    m.warnings.push_back(
        "range generator: no object point lies table_clearance_m above the table in this view: "
        "the occupancy grid waits for the next view");
    return;
  }
  // One occlusion ray per OGM voxel of the view: points that share a voxel make the same seen voxel,
  // and rays from at most a voxel apart cross nearly the same occluded ones. So a dense view costs
  // its surface in voxels, not its points (a 1.2 M-point view at 2 mm: ~40 k rays).
  const PointCloudSoA rays_from = rays_in_voxel_order(m.ogm, object, m.config.ogm_one_ray_per_voxel);
  // Step 1: each point's ray from the camera goes on past the point until it meets the scene (the
  // table); the point's voxel is seen (P(c) = ogm_seen_prior, seed: 1), the voxels of the occluded
  // segment unknown (ogm_occluded_prior, seed: 0.5).
  const std::size_t n = rays_from.size();
  std::vector<double> ox(n), oy(n), oz(n), dx(n), dy(n), dz(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p(rays_from.x[i], rays_from.y[i], rays_from.z[i]);
    const Eigen::Vector3d d = (p - camera).normalized();
    const Eigen::Vector3d start = p + m.config.ogm_voxel_m * d;  // do not hit the point's own surface
    ox[i] = start.x(), oy[i] = start.y(), oz[i] = start.z(), dx[i] = d.x(), dy[i] = d.y(), dz[i] = d.z();
  }
  RayHits hits;
  m.scene.cast_rays({ox, oy, oz, dx, dy, dz, m.config.max_occlusion_m}, hits);
  const std::vector<std::uint64_t> codes = ogm_voxels_of_rays(m.ogm, m.config, rays_from, {dx, dy, dz}, hits.t);
  m.probability.resize(codes.size());
  for (std::size_t i = 0; i < codes.size(); ++i)
    m.probability[i] = (codes[i] & 1) == 0 ? m.config.ogm_seen_prior : m.config.ogm_occluded_prior;
  std::vector<std::uint64_t> voxel_codes(codes.size());
  for (std::size_t i = 0; i < codes.size(); ++i) voxel_codes[i] = codes[i] >> 1;
  m.ogm.assign(std::move(voxel_codes));
  const std::size_t voxels = m.ogm.size();
  m.cx.resize(voxels), m.cy.resize(voxels), m.cz.resize(voxels);
  kernels::for_blocks(kernels::kOgmBlocking, voxels, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d c = m.ogm.centre(m.ogm.codes()[i]);
      m.cx[i] = c.x(), m.cy[i] = c.y(), m.cz[i] = c.z();
    }
  });
  m.where.resize(voxels);
  m.reference = object;
  m.pose = m.reference_pose = Eigen::Isometry3d::Identity();
  m.guess = Eigen::Matrix4f::Identity();
  m.moved = false;
  m.latched.clear(), m.latched_share.clear();
  m.is_latched.assign(voxels, 0);
}

HypothesisCloud RangeGenerator::generate(const LinkPoses& poses, const PointCloudSoA& input, double t_s) {
  Impl& m = *impl_;
  // An empty cloud (the hand hides the object, or the crop missed it) is no error once the OGM is
  // built: no motion can be seen, so the frame is a still one (Eq. 4.10 and the held contact go on).
  const bool given = input.size() > 0;
  if (given) check_cloud(input);
  if (m.ogm.empty()) throw InputError("range generator: initialize() first");
  m.warnings.clear();
  const PointCloudSoA object = given ? object_points(input, m.scene.table_height_m(), m.config.table_clearance_m,
                                                     m.config.cloud_cluster_gap_m, m.warnings)
                                     : PointCloudSoA{};
  const bool seen = object.size() > 0;  // a cloud all on the table is as good as none
  if (!seen)
    m.warnings.push_back(given ? "range generator: no object point lies table_clearance_m above the table: no "
                                 "motion test on that frame"
                               : "range generator: an empty object cloud (occluded or cropped away): no motion "
                                 "test on that frame");
  HypothesisCloud cloud;
  cloud.source = m.config.source;
  cloud.t_s = t_s;

  // Step 3 first (its answer decides step 2): ICP of this cloud onto the reference cloud, the
  // previous one (the seed) or the anchor (the cloud of the last detected motion), so that motion
  // below T_max a frame adds up.
  const bool anchored = m.config.motion_reference == MotionReference::kAnchor;
  const Eigen::Vector3d origin(m.reference.x[0], m.reference.y[0], m.reference.z[0]);
  const Impl::Registration icp = seen ? m.register_onto_reference(object, origin) : Impl::Registration{};
  const Eigen::Matrix4f& t = icp.transform;
  const bool converged = icp.converged;
  const double translation = t.block<3, 1>(0, 3).cast<double>().norm();
  const double rotation = Eigen::AngleAxisd(t.block<3, 3>(0, 0).cast<double>()).angle();
  if (poses.size() != m.robot.links().size()) throw InputError("range generator: link poses do not match the robot");
  SphereCloud spheres;
  m.robot.spheres_in_root(poses, m.config.links, spheres);
  // Nothing below throws: the state changes from here on.
  if (robot_moved(m.last_spheres, spheres, m.config.robot_motion_min_m)) m.robot_moved_t_s = t_s;
  m.last_spheres = spheres;
  const bool pushed = m.config.robot_motion_window_s <= 0 || t_s - m.robot_moved_t_s <= m.config.robot_motion_window_s;
  const bool moved =
      converged && pushed && (translation >= m.config.motion_translation_m || rotation >= m.config.motion_rotation_rad);

  // Step 2: the virtual contact sensor (Eq. 4.10) on every OGM voxel.
  m.moved = moved;
  if (moved && m.config.ogm_follows_object) {
    // ICP maps this cloud onto the reference (in coordinates centred at `origin`); the object moved
    // by the inverse, and the OGM with it (a rigid object).
    Eigen::Isometry3d to_reference = Eigen::Isometry3d::Identity();
    to_reference.matrix() = t.cast<double>();
    const Eigen::Isometry3d motion =
        Eigen::Translation3d(origin) * to_reference.inverse() * Eigen::Translation3d(-origin);
    m.pose = motion * m.reference_pose;
  }
  if (seen && (!anchored || moved)) {  // the next reference: this cloud
    m.reference = object;
    m.reference_pose = m.pose;
    m.guess = Eigen::Matrix4f::Identity();
  } else if (converged) {
    m.guess = t;
  }
  // Eq. 4.10 runs in the frame the OGM was built in: the spheres go there, the voxels stay put.
  const Eigen::Isometry3d to_ogm = m.pose.inverse();
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const Eigen::Vector3d c = to_ogm * Eigen::Vector3d(spheres.cx[k], spheres.cy[k], spheres.cz[k]);
    spheres.cx[k] = c.x(), spheres.cy[k] = c.y(), spheres.cz[k] = c.z();
  }
  std::vector<std::size_t> touching = m.sense_contact(spheres);
  // Step 4: on motion, hypotheses at the likely occupied voxels that touch the robot.
  std::vector<double> share = m.shares_of(touching, spheres);
  if (m.config.hold_contact) m.hold_contact(touching, share);
  for (std::size_t k = 0; k < touching.size(); ++k) {
    const std::size_t i = touching[k];
    const Eigen::Vector3d c = m.pose * Eigen::Vector3d(m.cx[i], m.cy[i], m.cz[i]);  // where the voxel is now
    cloud.push_back(c.x(), c.y(), c.z(), share[k]);
  }
  return cloud;
}

std::size_t RangeGenerator::ogm_voxels() const { return impl_->ogm.size(); }
bool RangeGenerator::last_motion() const { return impl_->moved; }
const std::vector<std::string>& RangeGenerator::last_warnings() const { return impl_->warnings; }

double RangeGenerator::ogm_probability(const Eigen::Vector3d& p) const {
  const std::uint32_t slot = impl_->ogm.find(impl_->pose.inverse() * p);  // kNoSlot before initialize() too
  return slot == kernels::kNoSlot ? -1.0 : impl_->probability[slot];
}

}  // namespace contactfuse
