// kernels/radix_sort — stable radix sort of (Morton code, index) pairs by code.
//
//   radix_sort_by_code(keys, buffer[, block_counts])   block_counts: the partition's per-block counts,
//                                                      kept by a caller that sorts every frame
//
// Precondition: keys.size() < 2^32. Why not a comparison sort: a cloud's codes share most of their
// high bits (a 1 m cube at 5 mm uses about 24 of the 63), so sorting only the bytes that differ
// between the smallest and largest code takes 3–4 linear passes instead of log2(n) comparisons per
// element. Byte digits: 11-bit digits save a pass but scatter into 2048 places, which measured slower
// on 1e6 keys. Stability keeps equal codes in index order, which fixes the order of every later
// floating-point sum.
//
// Large inputs (kRadixPartitionCutoff keys and up) are first partitioned on their top 8 differing
// bits — one stable scatter, in fixed blocks whose offsets come from per-block counts in block order —
// and each of the 256 parts, now cache-sized, is then LSD-sorted on the bits below, the parts in
// parallel. Every pass over 16 MB of keys in memory becomes one, and the rest run in cache. The result
// is the stable order, whatever the blocks or threads. Runs in the caller's arena.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "blocking.hpp"
#include "grid/voxelize.hpp"

namespace contactfuse::kernels {

namespace detail {

using Counts = std::array<std::array<std::uint32_t, 256>, 8>;

template <int kDigits>
inline void histogram(const CodeIndex* keys, std::size_t n, const std::array<int, 8>& digits, Counts& count) {
  std::array<int, kDigits> shift;
  for (int d = 0; d < kDigits; ++d) shift[static_cast<std::size_t>(d)] = 8 * digits[static_cast<std::size_t>(d)];
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < kDigits; ++d)
      ++count[static_cast<std::size_t>(d)][(keys[i].code >> shift[static_cast<std::size_t>(d)]) & 0xffU];
}

/// Stable LSD sort of data[0, n) on the bytes where `differing` has bits, with scratch[0, n) to
/// scatter into; the result ends in data.
inline void lsd_sort(CodeIndex* data, CodeIndex* scratch, std::size_t n, std::uint64_t differing) {
  std::array<int, 8> digits{};
  int used = 0;
  for (int b = 0; b < 8; ++b)
    if (((differing >> (8 * b)) & 0xffU) != 0) digits[static_cast<std::size_t>(used++)] = b;
  if (used == 0 || n < 2) return;
  // Histograms of just the differing bytes: zeroing all eight 256-entry tables cost more than
  // sorting a 40-point cloud.
  Counts count;
  for (int d = 0; d < used; ++d) count[static_cast<std::size_t>(d)].fill(0);
  switch (used) {  // a fixed trip count per key unrolls: a runtime one measured 7 % slower at 1e6 keys
    case 1: histogram<1>(data, n, digits, count); break;
    case 2: histogram<2>(data, n, digits, count); break;
    case 3: histogram<3>(data, n, digits, count); break;
    case 4: histogram<4>(data, n, digits, count); break;
    case 5: histogram<5>(data, n, digits, count); break;
    case 6: histogram<6>(data, n, digits, count); break;
    case 7: histogram<7>(data, n, digits, count); break;
    default: histogram<8>(data, n, digits, count); break;
  }
  CodeIndex* from = data;
  CodeIndex* to = scratch;
  for (int d = 0; d < used; ++d) {
    const int shift = 8 * digits[static_cast<std::size_t>(d)];
    auto& offset = count[static_cast<std::size_t>(d)];
    std::uint32_t sum = 0;
    for (std::uint32_t& c : offset) sum += std::exchange(c, sum);
    for (std::size_t i = 0; i < n; ++i) to[offset[(from[i].code >> shift) & 0xffU]++] = from[i];
    std::swap(from, to);
  }
  if (from != data) std::memcpy(data, from, n * sizeof(CodeIndex));
}

}  // namespace detail

using RadixBlockCounts = std::vector<std::array<std::uint32_t, 256>>;

inline void radix_sort_by_code(std::vector<CodeIndex>& keys, std::vector<CodeIndex>& buffer, RadixBlockCounts& count) {
  const std::size_t n = keys.size();
  if (n < 2) return;
  std::uint64_t all_or = 0, all_and = ~std::uint64_t{0};
  for (const CodeIndex& k : keys) all_or |= k.code, all_and &= k.code;
  const std::uint64_t differing = all_or ^ all_and;
  if (differing == 0) return;  // all codes equal: already in order
  buffer.resize(n);
  const int top = 63 - std::countl_zero(differing);  // highest bit that differs
  if (n < kRadixPartitionCutoff || top < 8) {
    detail::lsd_sort(keys.data(), buffer.data(), n, differing);
    return;
  }
  // 1. Stable partition into buffer on bits [shift, shift + 8): per-block counts, offsets in block
  //    order, a scatter per block. The block size is fixed, so offsets do not depend on threads.
  const int shift = top - 7;
  const auto part = [shift](const CodeIndex& k) { return static_cast<std::size_t>((k.code >> shift) & 0xffU); };
  const std::size_t blocks = (n + kRadixPartitionBlock - 1) / kRadixPartitionBlock;
  count.resize(blocks);
  parallel_range(blocks, 1, [&](std::size_t first, std::size_t last) {
    for (std::size_t b = first; b < last; ++b) {
      count[b].fill(0);
      for (std::size_t i = b * kRadixPartitionBlock; i < std::min(n, (b + 1) * kRadixPartitionBlock); ++i)
        ++count[b][part(keys[i])];
    }
  });
  std::array<std::uint32_t, 257> part_begin{};
  std::uint32_t sum = 0;
  for (std::size_t p = 0; p < 256; ++p) {
    part_begin[p] = sum;
    for (std::size_t b = 0; b < blocks; ++b) sum += std::exchange(count[b][p], sum);
  }
  part_begin[256] = sum;
  parallel_range(blocks, 1, [&](std::size_t first, std::size_t last) {
    for (std::size_t b = first; b < last; ++b)
      for (std::size_t i = b * kRadixPartitionBlock; i < std::min(n, (b + 1) * kRadixPartitionBlock); ++i)
        buffer[count[b][part(keys[i])]++] = keys[i];
  });
  // 2. Each part on the bits below `shift` (the bits above are equal within a part), in parallel,
  //    into keys as scratch; the result stays in buffer, which then becomes keys.
  const std::uint64_t below = differing & ((std::uint64_t{1} << shift) - 1);
  parallel_range(256, 1, [&](std::size_t first, std::size_t last) {
    for (std::size_t p = first; p < last; ++p)
      detail::lsd_sort(buffer.data() + part_begin[p], keys.data() + part_begin[p], part_begin[p + 1] - part_begin[p],
                       below);
  });
  keys.swap(buffer);
}

inline void radix_sort_by_code(std::vector<CodeIndex>& keys, std::vector<CodeIndex>& buffer) {
  RadixBlockCounts count;
  radix_sort_by_code(keys, buffer, count);
}

}  // namespace contactfuse::kernels
