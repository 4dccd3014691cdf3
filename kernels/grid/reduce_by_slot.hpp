// kernels/reduce_by_slot — rule 2 for the points whose voxel already has a slot in a grid: no sort.
//
//   reduce_by_slot(point_slot, points, slot_count, local_of_slot, out, scratch)
//
// The steady state of a stream: a cloud revisits the voxels the last clouds left, so its points are
// found in the grid, and grouping them by slot replaces sorting them by code (kernels/voxelize
// sorts only the rest). Output: one voxel per distinct slot; each voxel's sums run over its points in
// index order (detail::add_point's arithmetic), bit for bit what group_voxels would compute.
//
// From kSlotReducePartitionCutoff points on, the points are first partitioned stably by the high
// bits of their slot (a counting scatter in fixed blocks, as in kernels/radix_sort) into at most 256
// parts of consecutive slots; the parts are then reduced in parallel, each touching only its own
// slice of the slot range, which stays in cache, and the voxels come out slots ascending (a part
// scans its slice when that is dense, else sorts), so that the writes that follow walk the columns
// in order. Below the cut-off (or in a grid of at most 256 slots), one serial pass, voxels in the
// order of their first points: a small cloud's writes stay in cache, and sorting them cost a tenth
// of a stream frame. Which order depends only on the point and slot counts, never on the thread
// count. Pure function over spans; runs in the caller's arena.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "grid/voxelize.hpp"

namespace contactfuse::kernels {

/// Voxels that already have a slot: slots ascending when partitioned (from the cut-off on, in a grid of
/// more than 256 slots), else in the order of their first points.
struct SlotVoxels {
  std::vector<std::uint32_t> slots;
  std::vector<double> likelihood;  ///< min(1, Σ p) per voxel
  std::vector<double> fx, fy, fz;  ///< empty when the cloud carries no force
  std::size_t size() const { return slots.size(); }
};

/// Buffers reused between calls (a frame-rate caller allocates them once).
struct SlotReduceScratch {
  struct Entry {
    std::uint32_t slot, index;
    double p;
  };
  std::vector<Entry> entries;  // the points with a slot, by part
  std::vector<std::array<std::uint32_t, 256>> block_counts;  // partition: per block, per part
  std::vector<std::uint32_t> touched, order;  // per part: voxels met, then in slot order
  std::vector<VoxelSums> sums;  // per part: one per voxel met
  std::vector<std::uint32_t> part_begin, part_voxels, out_begin;
};

/// Precondition: point_slot has one entry per point (the slot of its voxel, < slot_count, or
/// kNoSlot to skip it); local_of_slot has slot_count entries, all kNoSlot, and is left so.
void reduce_by_slot(std::span<const std::uint32_t> point_slot, const CloudSpans& points, std::size_t slot_count,
                    std::span<std::uint32_t> local_of_slot, SlotVoxels& out, SlotReduceScratch& scratch);

}  // namespace contactfuse::kernels
