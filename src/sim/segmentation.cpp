// segment_object() of sim/depth_camera_model.hpp: the object's points by geometry alone.
#include <cmath>
#include <string>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/sim/depth_camera_model.hpp"

namespace contactfuse {

void SegmentationConfig::validate() const {
  const auto bad = [](const char* field, const char* rule) {
    return InputError(std::string("segmentation: ") + field + " must be " + rule);
  };
  if (!std::isfinite(table_height_m)) throw bad("table_height_m", "finite");
  if (!(std::isfinite(table_margin_m) && table_margin_m >= 0)) throw bad("table_margin_m", "finite and >= 0");
  if (!(std::isfinite(robot_margin_m) && robot_margin_m >= 0)) throw bad("robot_margin_m", "finite and >= 0");
  if (!crop_min_m.allFinite()) throw bad("crop_min_m", "finite");
  if (!(crop_max_m.allFinite() && (crop_max_m.array() > crop_min_m.array()).all()))
    throw bad("crop_max_m", "finite and > crop_min_m on every axis");
}

PointCloudSoA segment_object(const PointCloudSoA& points, const SphereCloud& robot,
                             const Eigen::Vector3d& object_position_m, const SegmentationConfig& config) {
  config.validate();
  if (points.y.size() != points.size() || points.z.size() != points.size())
    throw InputError("segmentation: the point cloud's x, y and z differ in length");
  const Eigen::Vector3d lo = object_position_m + config.crop_min_m, hi = object_position_m + config.crop_max_m;
  PointCloudSoA out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p(points.x[i], points.y[i], points.z[i]);
    if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;  // not near the object
    if (p.z() <= config.table_height_m + config.table_margin_m) continue;  // the table (and the object's rim)
    bool on_robot = false;  // self filter: O(points × spheres), a few thousand × ~100 per frame
    for (std::size_t j = 0; j < robot.size() && !on_robot; ++j) {
      const double ex = p.x() - robot.cx[j], ey = p.y() - robot.cy[j], ez = p.z() - robot.cz[j];
      const double reach = robot.r[j] + config.robot_margin_m;
      on_robot = ex * ex + ey * ey + ez * ez <= reach * reach;
    }
    if (on_robot) continue;
    out.x.push_back(p.x()), out.y.push_back(p.y()), out.z.push_back(p.z());
  }
  return out;
}

}  // namespace contactfuse
