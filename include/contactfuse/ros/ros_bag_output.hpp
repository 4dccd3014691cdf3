// contactfuse — fused frames as a ROS 1 bag, for replay in RViz (docs/ros.md).
//
//   RosBagFrameWriter bag("contacts.bag", "base_link");
//   bag.write(frame, integrator.space());         each frame run writes
//   bag.close();                                  the bag is complete only once closed
//
// Per frame, stamped with the frame's t: /contactfuse/contacts, a visualization_msgs/MarkerArray (a
// DELETEALL marker, then one sphere per contact: diameter 2·sigma but at least one voxel, coloured by
// its likelihood as in --save-space, id the track id when tracking, else its index), and
// /contactfuse/hypotheses, the space's live voxel centres as a sensor_msgs/PointCloud2 with float32
// fields x, y, z, likelihood (H, Eq. 4.14) and candidate (1 or 0). Both in `frame_id`.
// Errors: OutputError naming the file (also for t < 0, which ROS time cannot hold, and when contactfuse
// was built without ROS). Thread-safety: one writer, one thread at a time.
#pragma once

#include <memory>
#include <string>

#include "contactfuse/core/hypothesis_space.hpp"
#include "contactfuse/core/types.hpp"

namespace contactfuse {

namespace rosbag_io {
class FrameWriter;
}  // namespace rosbag_io

class RosBagFrameWriter {
 public:
  /// Creates the bag at `path`; messages call it `name` ("" = path), e.g. the file a partial one becomes.
  RosBagFrameWriter(const std::string& path, std::string frame_id, const std::string& name = "");
  ~RosBagFrameWriter();
  RosBagFrameWriter(const RosBagFrameWriter&) = delete;
  RosBagFrameWriter& operator=(const RosBagFrameWriter&) = delete;

  void write(const Frame& frame, const HypothesisSpace& space);
  void close();

 private:
  std::unique_ptr<rosbag_io::FrameWriter> writer_;
  std::string frame_id_;
};

}  // namespace contactfuse
