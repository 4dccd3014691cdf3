// kernels/blocking — every parallel stage's serial cut-off and grain, in one place (small_gicp style:
// explicit, per stage). Below the cut-off a loop runs inline, since waking a worker costs more than
// the loop; above it, tasks of `grain` elements.
//
// The values were set on the bench/ figures on this project's 2-core machine (docs/benchmarks.md):
// each cut-off is about where the 2-thread run of that stage stops being slower than 1 thread.
// Changing one changes speed only, never a result (each stage is tested 1 thread against 2).
#pragma once

#include "parallel.hpp"

namespace contactfuse::kernels {

inline constexpr Blocking kVoxelizeBlocking{8192, 2048};  ///< grid/voxelize: per point
inline constexpr Blocking kUnionFindBlocking{16384, 1024};  ///< fusion/union_find: per candidate
inline constexpr std::size_t kUnionFindRowGrain = 64;  ///< fusion/union_find: rows of the row sweep a task
inline constexpr Blocking kSphereBlocking{8192, 2048};  ///< geometry/spheres: per point
inline constexpr Blocking kCloudValidationBlocking{16384, 4096};  ///< core/cloud_validation: per point
inline constexpr Blocking kSpaceUpdateBlocking{16384, 4096};  ///< core/hypothesis_space: per voxel
inline constexpr std::size_t kRadixPartitionCutoff =
    65536;  ///< grid/radix_sort: from here, partition first (bench/ figures)
inline constexpr std::size_t kRadixPartitionBlock = 16384;  ///< grid/radix_sort: keys a block of the partition pass
inline constexpr std::size_t kSlotReducePartitionCutoff =
    8192;  ///< grid/reduce_by_slot: from here, partition by slot first (1e4-point update x1.2 over serial)
inline constexpr Blocking kOgmBlocking{8192, 2048};  ///< generators/range: per OGM voxel
inline constexpr std::size_t kOgmRaysPerChunk =
    2048;  ///< generators/range: occlusion rays a task (their voxels deduped together)
inline constexpr Blocking kRayBlocking{1024, 256};  ///< model/scene: per closest-point query
inline constexpr Blocking kRayPacketBlocking{64, 16};  ///< model/scene: per packet of 16 rays (the ray figures above)

}  // namespace contactfuse::kernels
