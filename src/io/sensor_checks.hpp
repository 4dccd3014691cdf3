// contactfuse — the checks a sensor reading passes however it arrives: as a sensor log's record
// (io/sensor_log.cpp, JSON Lines or .cfl) or as the values of a Pipeline step (streams/pipeline.cpp),
// so that the two refuse the same readings in the same words (docs/sensor_log.md, the bounds).
#pragma once

#include <cstddef>
#include <string>

#include <Eigen/Geometry>

#include "contactfuse/model/sensor_model.hpp"

namespace contactfuse::sensor_checks {

/// [N] or [N·m]: like fuse's force bound, a wrench component beyond it is a unit error.
inline constexpr double kMaxWrench = 1e12;

/// A joint reading of the map `field` ("positions" in a log): a non-empty name and a finite value.
void check_joint(const std::string& field, const std::string& name, double value);
/// wrench[i], in the order fx, fy, fz, tx, ty, tz: finite and within ±kMaxWrench.
void check_wrench_component(std::size_t i, double value);
/// The sensor model's pad of this id, checked to be within a pad's limits (a SensorModel built in
/// code may not be, and an int rows · cols that overflows would accept a reading of no values).
[[nodiscard]] const TactilePad& tactile_pad(const SensorModel& sensors, const std::string& id);
/// rows · cols of a pad within its limits.
[[nodiscard]] std::size_t taxel_count(const TactilePad& pad);
/// values[i] of a pad's reading: finite and ≥ 0 (docs/sensor_log.md: the unit is the producer's).
void check_taxel(std::size_t i, double value);
/// The rotation of an orientation quaternion whose norm lies within 0.01 of 1, normalised.
[[nodiscard]] Eigen::Matrix3d rotation_of(const Eigen::Quaterniond& orientation);

}  // namespace contactfuse::sensor_checks
