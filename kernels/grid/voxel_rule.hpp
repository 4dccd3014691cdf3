// kernels/voxel_rule — the one point → voxel rule of the hypothesis space (seed §4.2, fusion rule 1).
//
//   voxel index   k = floor(p / v) per axis, grid origin at 0; voxel centre (k + 0.5)·v
//   valid range   k in [kVoxelIndexMin, kVoxelIndexMax] = [−2^20, 2^20 − 1] per axis (21 bits), so
//                 that a voxel packs into one 63-bit Morton code (morton.hpp); at the default v = 5 mm
//                 that is ±5242.88 m around the origin. A point outside is rejected, never wrapped.
//
// The public API states the same rule (contactfuse/core/voxel_grid.hpp) and takes its voxel sizes
// there; this is where it is computed. Pure, constants and inline functions, thread-safe.
#pragma once

#include <cstdint>

namespace contactfuse::kernels {

inline constexpr int kMortonBitsPerAxis = 21;
inline constexpr std::int64_t kVoxelIndexMin = -(std::int64_t{1} << (kMortonBitsPerAxis - 1));
inline constexpr std::int64_t kVoxelIndexMax = (std::int64_t{1} << (kMortonBitsPerAxis - 1)) - 1;

/// Integer voxel coordinates; each within the range above.
struct VoxelIndex {
  std::int32_t x = 0, y = 0, z = 0;
  friend bool operator==(const VoxelIndex&, const VoxelIndex&) = default;
};

/// floor(p / v) when it lies in the valid range; false (and `out` untouched) for NaN, ±Inf or a
/// coordinate outside the range.
inline bool voxel_index_of(double p_m, double voxel_size_m, std::int32_t& out) {
  const double q = p_m / voxel_size_m;
  // Written so that NaN fails both comparisons; the range check comes first so that the cast below
  // is defined. floor by truncation: std::floor is a libm call on baseline x86-64 (no SSE4.1 round).
  if (!(q >= static_cast<double>(kVoxelIndexMin) && q < static_cast<double>(kVoxelIndexMax) + 1.0)) return false;
  const auto truncated = static_cast<std::int32_t>(q);
  out = truncated - (static_cast<double>(truncated) > q ? 1 : 0);
  return true;
}

/// Centre of voxel k on one axis: (k + 0.5)·v.
inline double voxel_centre(std::int32_t k, double voxel_size_m) {
  return (static_cast<double>(k) + 0.5) * voxel_size_m;
}

}  // namespace contactfuse::kernels
