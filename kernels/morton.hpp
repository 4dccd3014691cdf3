// kernels/morton — 63-bit Morton codes of voxel indices (21 bits per axis, x in bit 0, y in 1, z in 2).
//
//   encode_morton(VoxelIndex) -> uint64     decode_morton(uint64) -> VoxelIndex
//   kNoMortonCode                           a value no voxel encodes to (top bit set)
//
// Indices are biased by 2^20 so that the signed range [−2^20, 2^20 − 1] maps onto [0, 2^21). Sorting
// by code walks the grid along a Z-order curve, which keeps neighbouring voxels close in memory.
// Pure, branch-free, thread-safe.
#pragma once

#include <cstdint>

#include "contactfuse/voxel_grid.hpp"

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

/// True when k + d stays inside the valid index range on one axis.
constexpr bool index_in_range(std::int64_t k) { return k >= kVoxelIndexMin && k <= kVoxelIndexMax; }

}  // namespace contactfuse::kernels
