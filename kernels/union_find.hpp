// kernels/union_find — connected components of voxels under 26-adjacency (the `cluster` condensation).
//
//   label_26_connected(codes, roots)   roots[i] = smallest index j whose voxel is 26-connected to i's
//
// The seed clusters with PCL's Euclidean extraction, a k-d tree radius search per point (§4.6.2, and
// its remark that this slows down in cluttered spaces). Voxels make the neighbourhood discrete: a hash
// of the codes answers "is the neighbour occupied" in O(1), and a lock-free union-find (link the larger
// root under the smaller one by compare-and-swap, path halving on find) merges them in parallel. Since
// roots only ever move to smaller indices, every component ends at its minimum index whatever the
// schedule: the labels are identical for any thread count.
// Pure function over spans; runs in the caller's arena.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace contactfuse::kernels {

/// Below this many voxels the stages run serially.
inline constexpr std::size_t kUnionFindSerialCutoff = 8192;

/// Precondition: codes are distinct Morton codes (any order), codes.size() == roots.size() < 2^32 − 1.
void label_26_connected(std::span<const std::uint64_t> codes, std::span<std::uint32_t> roots);

}  // namespace contactfuse::kernels
