// Checks that rosbag can read a bag without reading outside its buffers. rosbag trusts a bag's
// lengths and index offsets (an index entry pointing past its chunk makes it read outside the chunk's
// buffer, a crash), and deserializes a message's array lengths as they come (a 24-byte message can
// claim 2^32 elements: gigabytes). So before rosbag sees them:
//   check_bag_structure(path)       every record of the file (format 2.0) inside the file, every chunk
//                                   unpacked to its stated size, every index entry at a message record
//                                   that lies inside its chunk; throws InputError naming the byte (a
//                                   compressed chunk that does not unpack is reported, not refused)
//   check_message_lengths(bytes, t) each length prefix of a serialized message of type t within the
//                                   bytes that follow it; throws InputError naming the field
// C++17 (compiled with ros_bag_io.cpp). Thread-safety: pure functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace contactfuse::rosbag_io {

/// The largest chunk unpacked to check it (and so the largest message read): 1 GiB.
inline constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 30;

/// What the check found that does not stop the reading.
struct BagStructure {
  /// Byte offsets of compressed chunks whose data does not unpack: rosbag rejects each of their
  /// messages as it reads them (it unpacks before it reads, so nothing is read out of bounds).
  std::vector<std::uint64_t> unpackable_chunks;
};
BagStructure check_bag_structure(const std::string& path);

/// The message types read (ros_bag_io.cpp).
enum class WireType { kJointState, kWrenchStamped, kPointCloud2, kPoseStamped, kFloat32MultiArray, kBool };
void check_message_lengths(const std::uint8_t* bytes, std::size_t size, WireType type);

}  // namespace contactfuse::rosbag_io
