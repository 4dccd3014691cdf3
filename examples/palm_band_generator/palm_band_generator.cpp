#include "palm_band_generator.hpp"

#include <cmath>
#include <memory>
#include <string>

#include <contactfuse/core/errors.hpp>

PalmBandGenerator::PalmBandGenerator(const contactfuse::RobotModel& robot,
                                     const contactfuse::GeneratorOptions& options) {
  std::string link = "palm_link";
  for (const auto& [key, value] : options) {
    if (key == "link") {
      link = value;
    } else if (key == "threshold_n") {
      std::size_t used = 0;
      try {
        threshold_n_ = std::stod(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != value.size() || !(threshold_n_ > 0) || !std::isfinite(threshold_n_))
        throw contactfuse::InputError("threshold_n must be a number > 0, got '" + value + "'");
    } else {
      throw contactfuse::InputError("unknown key '" + key + "' (known: link, threshold_n)");
    }
  }
  link_ = robot.link_index(link);
  if (link_ < 0) throw contactfuse::InputError("link '" + link + "' is not in the robot");
  if (robot.spheres(link_).empty()) throw contactfuse::InputError("link '" + link + "' has no spheres");
}

contactfuse::HypothesisCloud PalmBandGenerator::generate(const contactfuse::SensorFrame& frame,
                                                         const contactfuse::GeneratorContext& context) {
  contactfuse::HypothesisCloud cloud;  // empty: no force, no contact (the frame rule still hears from us)
  if (frame.wrench->force_n.norm() <= threshold_n_) return cloud;
  const auto& spheres = context.robot.spheres(link_);
  const Eigen::Isometry3d& pose = context.poses.at(static_cast<std::size_t>(link_));
  for (const contactfuse::LinkSphere& s : spheres) {
    const Eigen::Vector3d c = pose * s.center_m;
    cloud.push_back(c.x(), c.y(), c.z(), 1.0 / static_cast<double>(spheres.size()));
  }
  return cloud;
}

void register_palm_band_generator() {
  contactfuse::register_generator("palm_band", [](const contactfuse::RobotModel& robot, const contactfuse::SensorModel&,
                                                  const contactfuse::GeneratorOptions& options) {
    return std::make_unique<PalmBandGenerator>(robot, options);
  });
}
