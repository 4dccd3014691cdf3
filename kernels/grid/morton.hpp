// kernels/morton — 63-bit Morton codes of voxel indices (21 bits per axis, x in bit 0, y in 1, z in 2).
//
//   encode_morton(VoxelIndex) -> uint64     decode_morton(uint64) -> VoxelIndex
//   voxel_code_of(p, v, code) -> bool       the code of the voxel holding point p (false off the grid)
//   voxel_code_centre(code, v) -> Vector3d  the centre of that voxel
//   kNoMortonCode                           a value no voxel encodes to (top bit set)
//
// Indices are biased by 2^20 so that the signed range [−2^20, 2^20 − 1] maps onto [0, 2^21). Sorting
// by code walks the grid along a Z-order curve, which keeps neighbouring voxels close in memory.
// Pure, branch-free, thread-safe.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "grid/voxel_rule.hpp"

namespace contactfuse::kernels {

inline constexpr std::uint64_t kNoMortonCode = ~std::uint64_t{0};
inline constexpr std::uint64_t kMortonBias = std::uint64_t{1} << (kMortonBitsPerAxis - 1);

/// Inserts two zero bits after each of the low 21 bits of v.
constexpr std::uint64_t spread_bits_3d(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | (v << 32)) & 0x001f00000000ffffULL;
  v = (v | (v << 16)) & 0x001f0000ff0000ffULL;
  v = (v | (v << 8)) & 0x100f00f00f00f00fULL;
  v = (v | (v << 4)) & 0x10c30c30c30c30c3ULL;
  v = (v | (v << 2)) & 0x1249249249249249ULL;
  return v;
}

/// Inverse of spread_bits_3d: gathers every third bit, starting at bit 0.
constexpr std::uint64_t compact_bits_3d(std::uint64_t v) {
  v &= 0x1249249249249249ULL;
  v = (v ^ (v >> 2)) & 0x10c30c30c30c30c3ULL;
  v = (v ^ (v >> 4)) & 0x100f00f00f00f00fULL;
  v = (v ^ (v >> 8)) & 0x001f0000ff0000ffULL;
  v = (v ^ (v >> 16)) & 0x001f00000000ffffULL;
  v = (v ^ (v >> 32)) & 0x1fffffULL;
  return v;
}

/// Precondition: each index within [kVoxelIndexMin, kVoxelIndexMax] (voxel_index_of checks it).
constexpr std::uint64_t encode_morton(std::int32_t x, std::int32_t y, std::int32_t z) {
  const auto bias = [](std::int32_t k) { return static_cast<std::uint64_t>(std::int64_t{k} + kMortonBias); };
  return spread_bits_3d(bias(x)) | (spread_bits_3d(bias(y)) << 1) | (spread_bits_3d(bias(z)) << 2);
}
constexpr std::uint64_t encode_morton(const VoxelIndex& k) { return encode_morton(k.x, k.y, k.z); }

constexpr VoxelIndex decode_morton(std::uint64_t code) {
  const auto unbias = [](std::uint64_t u) {
    return static_cast<std::int32_t>(static_cast<std::int64_t>(u) - static_cast<std::int64_t>(kMortonBias));
  };
  return {unbias(compact_bits_3d(code)), unbias(compact_bits_3d(code >> 1)), unbias(compact_bits_3d(code >> 2))};
}

/// The one point → voxel rule (fusion rule 1): k = floor(p / v) per axis, encoded. False (and `code`
/// untouched) for NaN, ±Inf or a point outside the 21-bit range.
inline bool voxel_code_of(const Eigen::Vector3d& p_m, double voxel_size_m, std::uint64_t& code) {
  VoxelIndex k;
  if (!voxel_index_of(p_m.x(), voxel_size_m, k.x) || !voxel_index_of(p_m.y(), voxel_size_m, k.y) ||
      !voxel_index_of(p_m.z(), voxel_size_m, k.z))
    return false;
  code = encode_morton(k);
  return true;
}

/// The one voxel → centre rule: (k + 0.5)·v per axis.
inline Eigen::Vector3d voxel_code_centre(std::uint64_t code, double voxel_size_m) {
  const VoxelIndex k = decode_morton(code);
  return {voxel_centre(k.x, voxel_size_m), voxel_centre(k.y, voxel_size_m), voxel_centre(k.z, voxel_size_m)};
}

/// True when k + d stays inside the valid index range on one axis.
constexpr bool index_in_range(std::int64_t k) { return k >= kVoxelIndexMin && k <= kVoxelIndexMax; }

}  // namespace contactfuse::kernels
