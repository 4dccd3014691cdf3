// contactfuse — the voxel grid of the hypothesis space (seed §4.2, "hypothesis space").
//
//   voxel index   k = floor(p / v) per axis, grid origin at 0; voxel centre (k + 0.5)·v
//   valid range   k in [−2^20, 2^20 − 1] per axis (21 bits), so that a voxel packs into one 63-bit
//                 Morton code; at the default v = 5 mm that is ±5242.88 m around the origin. A point
//                 outside is rejected, never wrapped.
//
// The rule itself is computed in one place, the kernels' voxel_rule.hpp; this header gives what the
// API needs of it: the accepted voxel sizes and a voxel's index.
// Thread-safety: constants and pure functions only.
#pragma once

#include <cstdint>

namespace contactfuse {

inline constexpr double kDefaultVoxelSizeM = 0.005;
/// Accepted voxel sizes: below a micrometre or above a kilometre is a unit mistake, and the bound keeps
/// every coordinate, and every sum of them, far from overflow.
inline constexpr double kMinVoxelSizeM = 1e-6;
inline constexpr double kMaxVoxelSizeM = 1e3;

inline bool valid_voxel_size(double voxel_size_m) {
  return voxel_size_m >= kMinVoxelSizeM && voxel_size_m <= kMaxVoxelSizeM;  // false for NaN
}

/// A voxel's integer coordinates (the rule above), as HypothesisSpace reports them.
struct VoxelIndex {
  std::int32_t x = 0, y = 0, z = 0;
  friend bool operator==(const VoxelIndex&, const VoxelIndex&) = default;
};

}  // namespace contactfuse
