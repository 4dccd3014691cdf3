#include "io/sensor_checks.hpp"

#include <cmath>

#include "contactfuse/core/errors.hpp"
#include "util/text_format.hpp"

namespace contactfuse::sensor_checks {

void check_joint(const std::string& field, const std::string& name, double value) {
  if (name.empty()) throw InputError(field + " has an empty joint name");
  if (!std::isfinite(value))
    throw InputError(field + "[" + json_quoted(name) + "] = " + format_number(value) + " is not finite");
}

void check_wrench_component(std::size_t i, double value) {
  if (!std::isfinite(value))
    throw InputError("wrench[" + std::to_string(i) + "] = " + format_number(value) + " is not finite");
  if (!(std::abs(value) <= kMaxWrench))
    throw InputError("wrench[" + std::to_string(i) + "] = " + format_number(value) + " is beyond ±1e12");
}

const TactilePad& tactile_pad(const SensorModel& sensors, const std::string& id) {
  const TactilePad* pad = nullptr;
  for (const TactilePad& p : sensors.pads)
    if (p.id == id) pad = &p;
  if (!pad) throw InputError("pad " + json_quoted(id) + " is not in the sensor model");
  if (!pad->within_limits())
    throw InputError("pad " + json_quoted(pad->id) + " is " + std::to_string(pad->rows) + " x " +
                     std::to_string(pad->cols) + " taxels in the sensor model, beyond the limits (1 to " +
                     std::to_string(TactilePad::kMaxSide) + " each, at most " + std::to_string(TactilePad::kMaxTaxels) +
                     " taxels)");
  return *pad;
}

std::size_t taxel_count(const TactilePad& pad) {
  return static_cast<std::size_t>(pad.rows) * static_cast<std::size_t>(pad.cols);
}

void check_taxel(std::size_t i, double value) {
  if (!std::isfinite(value))
    throw InputError("values[" + std::to_string(i) + "] = " + format_number(value) + " is not finite");
  if (!(value >= 0.0)) throw InputError("values[" + std::to_string(i) + "] = " + format_number(value) + " is negative");
}

Eigen::Matrix3d rotation_of(const Eigen::Quaterniond& orientation) {
  const double norm = orientation.norm();
  if (!(std::abs(norm - 1.0) <= 0.01))
    throw InputError("orientation has norm " + format_number(norm) + "; a rotation quaternion has norm 1");
  return orientation.normalized().toRotationMatrix();
}

}  // namespace contactfuse::sensor_checks
