// Fused frames to a ROS bag (contactfuse/ros/ros_bag_output.hpp): contacts and voxels to plain arrays
// here, the ROS messages in ros_bag_io.cpp.
#include "contactfuse/ros/ros_bag_output.hpp"

#include <algorithm>
#include <limits>

#include "contactfuse/export/space_export.hpp"
#include "ros/ros_bag_io.hpp"

namespace contactfuse {

RosBagFrameWriter::RosBagFrameWriter(const std::string& path, std::string frame_id, const std::string& name)
    : writer_(std::make_unique<rosbag_io::FrameWriter>(path, name.empty() ? path : name)),
      frame_id_(std::move(frame_id)) {}

RosBagFrameWriter::~RosBagFrameWriter() = default;

void RosBagFrameWriter::write(const Frame& frame, const HypothesisSpace& space) {
  std::vector<rosbag_io::MarkerSphere> spheres;
  spheres.reserve(frame.contacts.size());
  const double voxel_m = space.voxel_size_m();
  for (std::size_t i = 0; i < frame.contacts.size(); ++i) {
    const Contact& c = frame.contacts[i];
    rosbag_io::MarkerSphere s;
    s.x = c.position_m.x(), s.y = c.position_m.y(), s.z = c.position_m.z();
    s.diameter_m = std::max(2.0 * c.sigma_m, voxel_m);
    const VoxelColour colour = likelihood_colour(c.likelihood, true);
    s.r = colour.r / 255.0f, s.g = colour.g / 255.0f, s.b = colour.b / 255.0f, s.a = 0.8f;
    // A marker id is an int32: a track id beyond it (after 2^31 tracks) wraps, which RViz only
    // sees as a new marker.
    const std::int64_t id = c.id >= 0 ? c.id : static_cast<std::int64_t>(i);
    s.id = static_cast<std::int32_t>(id % std::numeric_limits<std::int32_t>::max());
    spheres.push_back(s);
  }
  const std::vector<HypothesisSpace::FusedVoxel> voxels = space.voxels();
  std::vector<float> packed;
  packed.reserve(5 * voxels.size());
  for (const auto& v : voxels) {
    packed.push_back(static_cast<float>(v.centre_m.x()));
    packed.push_back(static_cast<float>(v.centre_m.y()));
    packed.push_back(static_cast<float>(v.centre_m.z()));
    packed.push_back(static_cast<float>(v.fused_likelihood));
    packed.push_back(v.candidate ? 1.0f : 0.0f);
  }
  writer_->write(frame.t_s, frame_id_, spheres, packed);
}

void RosBagFrameWriter::close() { writer_->close(); }

}  // namespace contactfuse
