#include "contactfuse/sim/depth_camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "contactfuse/core/errors.hpp"

namespace contactfuse {
namespace {

void require(bool ok, const char* field, const char* rule) {
  if (!ok) throw InputError(std::string("depth camera model: ") + field + " must be " + rule);
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

void DepthCameraModelConfig::validate() const {
  const auto finite_ge = [](double v, double lo) { return std::isfinite(v) && v >= lo; };
  require(finite_ge(axial_noise_per_m, 0), "axial_noise_per_m", "finite and >= 0");
  require(finite_ge(baseline_m, 0) && baseline_m > 0, "baseline_m", "finite and > 0");
  require(finite_ge(disparity_step_px, 0), "disparity_step_px", "finite and >= 0");
  require(finite_ge(lateral_jitter_px, 0), "lateral_jitter_px", "finite and >= 0");
  require(min_incidence_cos >= 0 && min_incidence_cos <= 1, "min_incidence_cos", "in [0, 1]");
  require(dropout_probability >= 0 && dropout_probability <= 1, "dropout_probability", "in [0, 1]");
  require(finite_ge(min_range_m, 0), "min_range_m", "finite and >= 0");
  require(finite_ge(max_range_m, 0) && max_range_m > min_range_m, "max_range_m", "finite and > min_range_m");
  require(finite_ge(max_depth_jump_m, 0) && max_depth_jump_m > 0, "max_depth_jump_m", "finite and > 0");
  require(finite_ge(noise_scale, 0), "noise_scale", "finite and >= 0");
}

PixelWindow box_window(const DepthCamera& camera, const Eigen::Isometry3d& camera_pose, const Eigen::AlignedBox3d& box,
                       double margin_m) {
  const Eigen::AlignedBox3d grown(box.min().array() - margin_m, box.max().array() + margin_m);
  const Eigen::Isometry3d to_camera = camera_pose.inverse();
  double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d p = to_camera * grown.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
    if (!(p.z() > 1e-9)) return {0, 0, camera.width, camera.height};  // reaches behind the camera: no bound
    const double u = camera.fx * p.x() / p.z() + camera.cx, v = camera.fy * p.y() / p.z() + camera.cy;
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  const auto clip = [](double x, int size) { return static_cast<int>(std::clamp(x, 0.0, static_cast<double>(size))); };
  return {clip(std::floor(u0), camera.width), clip(std::floor(v0), camera.height),
          clip(std::ceil(u1) + 1, camera.width), clip(std::ceil(v1) + 1, camera.height)};
}

double measured_depth_m(double z_m, double fx_px, const DepthCameraModelConfig& config, NoiseStream& noise) {
  double z = z_m + noise.gaussian(config.axial_noise_per_m * config.noise_scale * z_m * z_m);
  if (config.disparity_step_px > 0 && z > 0) {
    // Disparity d = f·b/z is what the sensor measures, in steps of 1/8 px; depth is read back from it.
    const double fb = fx_px * config.baseline_m;
    const double steps = std::round(fb / z / config.disparity_step_px);
    z = steps > 0 ? fb / (steps * config.disparity_step_px) : kNaN;
  }
  return z >= config.min_range_m && z <= config.max_range_m ? z : kNaN;
}

PointCloudSoA render_depth(const Scene& scene, const DepthCamera& camera, const Eigen::Isometry3d& camera_pose,
                           const DepthCameraModelConfig& config, NoiseStream& noise, const PixelWindow& window) {
  config.validate();
  if (!camera.within_limits() || !(camera.fx > 0) || !(camera.fy > 0) || !std::isfinite(camera.fx) ||
      !std::isfinite(camera.fy) || !std::isfinite(camera.cx) || !std::isfinite(camera.cy))
    throw InputError(
        "depth camera model: the camera needs a size within DepthCamera's limits and finite, positive focal lengths");
  const PixelWindow w = window.empty() ? PixelWindow{0, 0, camera.width, camera.height} : window;
  const int width = w.u_end - w.u_begin, height = w.v_end - w.v_begin;
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const double jitter = config.lateral_jitter_px * config.noise_scale;
  const Eigen::Matrix3d R = camera_pose.linear();
  const Eigen::Vector3d o = camera_pose.translation();
  // Three rays a pixel: its own, and two a tenth of a pixel to the right and down, whose hits give the
  // surface's normal there (the scene gives no normals; image neighbours do not work either, since a
  // grazing surface's neighbours lie far apart in depth).
  constexpr double kProbe = 0.1;
  std::vector<double> ox(3 * n, o.x()), oy(3 * n, o.y()), oz(3 * n, o.z()), dx(3 * n), dy(3 * n), dz(3 * n);
  const auto set_ray = [&](std::size_t k, double u, double v) {
    const Eigen::Vector3d d = R * Eigen::Vector3d((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
    dx[k] = d.x(), dy[k] = d.y(), dz[k] = d.z();  // optical z = 1: a hit's t along d is its depth
  };
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const double ju = noise.gaussian(jitter), jv = noise.gaussian(jitter);
      const double pu = w.u_begin + u + ju, pv = w.v_begin + v + jv;
      const std::size_t k = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
      set_ray(k, pu, pv), set_ray(n + k, pu + kProbe, pv), set_ray(2 * n + k, pu, pv + kProbe);
    }
  RayHits hits;
  scene.cast_rays({ox, oy, oz, dx, dy, dz, config.max_range_m * 2}, hits);

  const auto hit_point = [&](std::size_t k) {
    return Eigen::Vector3d(o + hits.t[k] * Eigen::Vector3d(dx[k], dy[k], dz[k]));
  };
  const auto same_mesh = [&](std::size_t k, std::size_t m) {
    return std::isfinite(hits.t[m]) && hits.geometry[m] == hits.geometry[k];
  };
  const auto jump = [&](std::size_t k, std::size_t m) {
    return std::abs(hits.t[m] - hits.t[k]) > config.max_depth_jump_m;
  };
  const double dropout = scaled_probability(config.dropout_probability, config.noise_scale);
  PointCloudSoA out;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
      const bool hole = noise.bernoulli(dropout);  // drawn for every pixel: the stream stays aligned
      double z = kNaN;
      if (std::isfinite(hits.t[k]))
        z = measured_depth_m(hits.t[k], camera.fx, config, noise);
      else
        (void)noise.gaussian();  // the one draw a hit makes
      if (hole || !std::isfinite(z)) continue;
      // A surface seen edge-on sends the projected pattern away: no return. A probe a tenth of a pixel
      // away that lands far off on the same mesh means that (or a fold of it): no return either. On a
      // silhouette (a probe on another mesh, or none) the normal is unknown and the pixel is kept.
      if (same_mesh(k, n + k) && same_mesh(k, 2 * n + k)) {
        if (jump(k, n + k) || jump(k, 2 * n + k)) continue;
        const Eigen::Vector3d p = hit_point(k);
        const Eigen::Vector3d normal = (hit_point(n + k) - p).cross(hit_point(2 * n + k) - p);
        const Eigen::Vector3d ray(dx[k], dy[k], dz[k]);
        if (normal.norm() > 0 && std::abs(normal.normalized().dot(ray.normalized())) < config.min_incidence_cos)
          continue;
      }
      const Eigen::Vector3d p = camera_pose * Eigen::Vector3d(z * (w.u_begin + u - camera.cx) / camera.fx,
                                                              z * (w.v_begin + v - camera.cy) / camera.fy, z);
      out.x.push_back(p.x()), out.y.push_back(p.y()), out.z.push_back(p.z());
    }
  return out;
}

}  // namespace contactfuse
