#include "contactfuse/generators/pose_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "contactfuse/core/errors.hpp"

namespace contactfuse {

void ObjectPoseRefinementConfig::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(start_correspondence_m)) throw InputError("pose refinement: start_correspondence_m must be > 0");
  if (!(positive(final_correspondence_m) && final_correspondence_m <= start_correspondence_m))
    throw InputError("pose refinement: final_correspondence_m must lie in (0, start_correspondence_m]");
  if (max_iterations < 1) throw InputError("pose refinement: max_iterations must be >= 1");
  if (!positive(converged_step_m)) throw InputError("pose refinement: converged_step_m must be > 0");
  if (min_points < 3) throw InputError("pose refinement: min_points must be >= 3");
  if (!(min_inlier_fraction > 0 && min_inlier_fraction <= 1))
    throw InputError("pose refinement: min_inlier_fraction must lie in (0, 1]");
  if (!positive(max_rms_m)) throw InputError("pose refinement: max_rms_m must be > 0");
  if (max_points < 3) throw InputError("pose refinement: max_points must be >= 3");
}

namespace {

/// The cloud points (every k-th finite one) that the registration uses, in the root frame.
Eigen::Matrix3Xd thinned(const PointCloudSoA& cloud, std::size_t max_points) {
  std::vector<std::size_t> finite;
  finite.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (std::isfinite(cloud.x[i]) && std::isfinite(cloud.y[i]) && std::isfinite(cloud.z[i])) finite.push_back(i);
  const std::size_t stride = std::max<std::size_t>(1, (finite.size() + max_points - 1) / max_points);
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>((finite.size() + stride - 1) / stride));
  for (std::size_t k = 0, j = 0; k < finite.size(); k += stride, ++j) {
    const std::size_t i = finite[k];
    out.col(static_cast<Eigen::Index>(j)) << cloud.x[i], cloud.y[i], cloud.z[i];
  }
  return out;
}

/// Every column moved by `t` (spelled out: Transform · Matrix3Xd is not a point transform in every
/// Eigen version).
Eigen::Matrix3Xd moved(const Eigen::Isometry3d& t, const Eigen::Matrix3Xd& points) {
  return (t.linear() * points).colwise() + t.translation();
}

/// Matches of the cloud (object frame) to the surface within `radius_m`: the matched columns of
/// both.
struct Matches {
  Eigen::Matrix3Xd cloud, surface;
  double rms_m = 0;
};

Matches match(const Scene& object, const Eigen::Matrix3Xd& q, double radius_m) {
  const std::size_t n = static_cast<std::size_t>(q.cols());
  std::vector<double> x(n), y(n), z(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = q.col(static_cast<Eigen::Index>(i));
    x[i] = c.x(), y[i] = c.y(), z[i] = c.z();
  }
  ClosestPoints near;
  object.closest_points(x, y, z, radius_m, near);
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) m += near.geometry[i] >= 0;
  Matches out;
  out.cloud.resize(3, static_cast<Eigen::Index>(m));
  out.surface.resize(3, static_cast<Eigen::Index>(m));
  double sum = 0;
  for (std::size_t i = 0, j = 0; i < n; ++i) {
    if (near.geometry[i] < 0) continue;
    out.cloud.col(static_cast<Eigen::Index>(j)) = q.col(static_cast<Eigen::Index>(i));
    out.surface.col(static_cast<Eigen::Index>(j)) << near.x[i], near.y[i], near.z[i];
    sum += near.distance[i] * near.distance[i];
    ++j;
  }
  out.rms_m = m > 0 ? std::sqrt(sum / static_cast<double>(m)) : 0.0;
  return out;
}

/// One Gauss–Newton step of point-to-plane ICP: the small rigid motion A (rotation about the
/// matches' centroid, then a shift) that best moves each cloud point onto the tangent plane of its
/// nearest surface point, the plane's normal being the direction from that point to the cloud point
/// (exact for the nearest point on a face; across an edge it is the edge's bisector). Unlike a
/// point-to-point fit (Umeyama), points along a face do not hold back a slide along it, so a box's
/// long face converges in a few steps. Directions no match constrains (a cylinder's spin about its
/// axis) are held by a small damping.
Eigen::Isometry3d point_to_plane_step(const Matches& m) {
  const Eigen::Vector3d centroid = m.cloud.rowwise().mean();
  Eigen::Matrix<double, 6, 6> jtj = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> jtr = Eigen::Matrix<double, 6, 1>::Zero();
  for (Eigen::Index i = 0; i < m.cloud.cols(); ++i) {
    const Eigen::Vector3d offset = m.cloud.col(i) - m.surface.col(i);
    const double d = offset.norm();
    if (d < 1e-9) continue;  // on the surface: no normal to use (and no residual)
    const Eigen::Vector3d n = offset / d;
    Eigen::Matrix<double, 6, 1> j;
    j << (m.cloud.col(i) - centroid).cross(n), n;  // d(residual)/d(ω, v)
    jtj.noalias() += j * j.transpose();
    jtr.noalias() += j * d;
  }
  jtj.diagonal().array() += 1e-9 + 1e-6 * jtj.trace() / 6.0;
  const Eigen::Matrix<double, 6, 1> x = jtj.ldlt().solve(-jtr);
  const Eigen::Vector3d omega = x.head<3>(), shift = x.tail<3>();
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  if (omega.norm() > 0) a.linear() = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
  a.translation() = centroid - a.linear() * centroid + shift;
  return a;
}

}  // namespace

ObjectPoseRefinement refine_object_pose(const Scene& object, const PointCloudSoA& cloud_root,
                                        const Eigen::Isometry3d& initial, const ObjectPoseRefinementConfig& config) {
  config.validate();
  ObjectPoseRefinement out;
  out.pose = initial;
  const Eigen::Matrix3Xd p = thinned(cloud_root, config.max_points);
  out.used = static_cast<std::size_t>(p.cols());
  if (out.used < config.min_points) {
    out.reason = "the cloud has " + std::to_string(out.used) + " finite points, fewer than min_points";
    return out;
  }
  Eigen::Isometry3d pose = initial;
  double radius = config.start_correspondence_m;
  for (int it = 0; it < config.max_iterations; ++it) {
    out.iterations = it + 1;
    const Eigen::Matrix3Xd q = moved(pose.inverse(), p);  // the cloud in the object frame
    const Matches m = match(object, q, radius);
    if (static_cast<std::size_t>(m.cloud.cols()) < config.min_points) break;  // judged below, at the final radius
    const Eigen::Isometry3d a = point_to_plane_step(m);
    pose = pose * a.inverse();
    const double step = (moved(a, m.cloud) - m.cloud).colwise().norm().maxCoeff();
    // Converged when a step barely moves the cloud and the radius no longer shrinks (it settles at
    // three times the residual, or at the final radius).
    const double before = radius;
    radius = std::clamp(3.0 * m.rms_m, config.final_correspondence_m, radius);
    if (step < config.converged_step_m && radius == before) break;
  }
  const Matches end = match(object, moved(pose.inverse(), p), config.final_correspondence_m);
  out.inliers = static_cast<std::size_t>(end.cloud.cols());
  out.rms_m = end.rms_m;
  if (out.inliers < config.min_points)
    out.reason = std::to_string(out.inliers) + " points on the surface at the end, fewer than min_points";
  else if (static_cast<double>(out.inliers) < config.min_inlier_fraction * static_cast<double>(out.used))
    out.reason = std::to_string(out.inliers) + " of " + std::to_string(out.used) +
                 " points on the surface, under min_inlier_fraction";
  else if (out.rms_m > config.max_rms_m)
    out.reason = "residual " + std::to_string(out.rms_m) + " m above max_rms_m";
  out.accepted = out.reason.empty();
  if (out.accepted) out.pose = pose;
  return out;
}

}  // namespace contactfuse
