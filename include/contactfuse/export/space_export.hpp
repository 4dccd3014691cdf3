// contactfuse — the fused hypothesis space as files a viewer opens (seed Fig. 4.11: the cloud of
// hypotheses, likelihood as colour).
//
//   write_space_ply(space, "touch.ply")   every live voxel centre as a PLY vertex (CloudCompare, MeshLab)
//   write_space_octomap(space, "touch.ot")  the same voxels in an OctoMap ColorOcTree (octovis)
//
// Colour: candidates (a regular entry, no null) on a green ramp from dark (H → 0) to light (H = 1), as
// in Fig. 4.11; voxels that can never be a contact (support only, or null) grey. The PLY also carries
// the exact fused likelihood H (Eq. 4.14) and the candidate flag as vertex properties.
//
// Errors: OutputError naming the file when it cannot be written; write_space_octomap also throws
// OutputError when a voxel lies beyond OctoMap's 16-bit key range (±2^15 voxels from the origin).
// Thread-safety: reads the space only; run it while nothing writes to that space.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "contactfuse/core/hypothesis_space.hpp"

namespace contactfuse {

struct VoxelColour {
  std::uint8_t r = 0, g = 0, b = 0;
};
/// The colour of a voxel of fused likelihood h (clamped to [0, 1]), candidate or not.
[[nodiscard]] VoxelColour likelihood_colour(double h, bool candidate);

/// ASCII PLY, one vertex per live voxel in slot order: float x y z [m], uchar red green blue,
/// float likelihood, uchar candidate. Returns the number of vertices.
std::size_t write_space_ply(const HypothesisSpace& space, const std::string& path);

/// OctoMap ColorOcTree (`.ot`) at the space's voxel size, on the same grid (OctoMap's voxel k spans
/// [k·v, (k + 1)·v) as ours does). Occupancy is max(H, 0.51) so that octovis shows every hypothesis as
/// occupied; the colour carries H. Returns the number of voxels written.
std::size_t write_space_octomap(const HypothesisSpace& space, const std::string& path);

}  // namespace contactfuse
