// contactfuse — the Morton voxel grid: dense slots indexed by the 63-bit Morton code of their voxel.
//
//   MortonGrid grid(0.005);                 voxel edge [m] (validated by the owner)
//   grid.code_of(p, code) / centre(code)    the point → voxel and voxel → centre rules (kernels/morton)
//   grid.find(code) -> slot or kNoSlot      open-addressing index (kernels/hash_index)
//   grid.reserve(n); grid.append(code)      grow: reserve allocates, append never does
//   grid.assign(codes)                      bulk build from unique codes (slot i = codes[i])
//   grid.compact(keep)                      keep only these slots, in order
//
// The grid owns the slot → code array and the code → slot index; payload columns (likelihoods,
// probabilities, centres, …) belong to the owner, indexed by the same slot, in structure-of-arrays.
// One grid serves the hypothesis space, the range generator's occupancy grid and the swept-space set.
// Slots are never reused: the owner compacts when emptied slots pile up.
//
// Thread-safety: const members may run concurrently; a non-const member needs exclusive access.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "contactfuse/core/voxel_grid.hpp"
#include "grid/hash_index.hpp"
#include "grid/morton.hpp"

namespace contactfuse {

class MortonGrid {
 public:
  explicit MortonGrid(double voxel_size_m = kDefaultVoxelSizeM);

  double voxel_size_m() const { return voxel_size_m_; }
  bool code_of(const Eigen::Vector3d& p_m, std::uint64_t& code) const {
    return kernels::voxel_code_of(p_m, voxel_size_m_, code);
  }
  Eigen::Vector3d centre(std::uint64_t code) const { return kernels::voxel_code_centre(code, voxel_size_m_); }

  std::size_t size() const { return codes_.size(); }  ///< slots, emptied ones included
  bool empty() const { return codes_.empty(); }
  std::span<const std::uint64_t> codes() const { return codes_; }  ///< slot → code

  /// Slot of a code, or kernels::kNoSlot.
  std::uint32_t find(std::uint64_t code) const { return kernels::hash_index_find(keys_, slots_, code); }
  /// Slot of the voxel holding p, or kernels::kNoSlot (also off the grid).
  std::uint32_t find(const Eigen::Vector3d& p_m) const;

  /// Makes room for `slots` slots in all: afterwards append() allocates nothing until then. May
  /// throw std::bad_alloc, leaving the grid as it was (a larger index is built aside first).
  void reserve(std::size_t slots);
  /// New slot for a code that is absent; precondition: reserve() made room. Never throws.
  std::uint32_t append(std::uint64_t code) noexcept;

  /// Replaces the contents: slot i gets codes[i]. Codes must be unique.
  void assign(std::vector<std::uint64_t> codes);

  /// Keeps the slots listed (ascending), renumbered 0, 1, …; builds the new index before it moves
  /// anything, so std::bad_alloc leaves the grid as it was.
  void compact(std::span<const std::uint32_t> keep);

  void clear();

 private:
  void rebuild_index(std::size_t capacity_for);

  double voxel_size_m_;
  std::vector<std::uint64_t> codes_;  // slot → code
  std::vector<std::uint64_t> keys_;  // index cells: code or kNoMortonCode
  std::vector<std::uint32_t> slots_;  // index cells: slot
};

/// Geometric growth for payload columns, so that clouds adding a few voxels each do not reallocate
/// every time.
template <class T>
void reserve_geometric(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(std::max(n, 2 * v.capacity()));
}

}  // namespace contactfuse
