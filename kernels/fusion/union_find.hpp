// kernels/union_find — connected components of voxels under 26-adjacency (the `cluster` condensation).
//
//   label_26_connected(codes, roots)   roots[i] = smallest index j whose voxel is 26-connected to i's
//
// The seed clusters with PCL's Euclidean extraction, a k-d tree radius search per point (§4.6.2, and
// its remark that this slows down in cluttered spaces). On a voxel grid the neighbourhood is discrete,
// and the path is chosen by density:
//   dense  — the candidates' bounding box as a bit grid (rows of constant (y, z), bits over x) takes
//            at most 1 word a voxel (3 from 16Ki voxels): compact contacts and clutter. No sort: each run of consecutive x
//            is one node, and a row is joined to the four rows after it by word-wide bit operations,
//            a branch per pair of touching runs rather than per voxel;
//   sparse — otherwise: sort the voxels row-major (z, y, x), keys packed to their bounding box, so each
//            row is a contiguous run, and merge each row with the four rows after it; a row is found
//            in a dense table over the box when the box is small next to the voxel count, else in a
//            hash table.
// Either way the union-find is lock-free in parallel (link the larger root under the smaller by
// compare-and-swap, path halving); small inputs, or a one-thread arena, take a plain serial union by
// size with no atomics. The label of a voxel is the smallest input index in its component: unique, so
// identical for either path, any thread count and any schedule.
// Pure function over spans; runs in the caller's arena.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "blocking.hpp"
#include "grid/voxelize.hpp"

namespace contactfuse::kernels {

/// Below this many voxels the stages run serially.
inline constexpr std::size_t kUnionFindSerialCutoff = kUnionFindBlocking.serial_cutoff;

/// Buffers reused between calls (a frame-rate caller allocates them once).
struct UnionFindScratch {
  std::vector<CodeIndex> keys, sort_buffer;
  std::vector<std::array<std::uint32_t, 256>> sort_counts;  // radix_sort_by_code's block counts
  std::vector<std::uint32_t> row_begin, row_slots, parent, smallest, size;
  std::vector<std::uint64_t> row_keys, xs, run_starts;
  std::vector<std::uint32_t> run_rank, run_root;
};

/// Precondition: codes are distinct Morton codes (any order), codes.size() == roots.size() < 2^32 − 1.
void label_26_connected(std::span<const std::uint64_t> codes, std::span<std::uint32_t> roots,
                        UnionFindScratch& scratch);
inline void label_26_connected(std::span<const std::uint64_t> codes, std::span<std::uint32_t> roots) {
  UnionFindScratch scratch;
  label_26_connected(codes, roots, scratch);
}

}  // namespace contactfuse::kernels
