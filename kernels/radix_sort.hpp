// kernels/radix_sort — stable LSD radix sort of (Morton code, index) pairs by code.
//
//   radix_sort_by_code(keys, buffer)
//
// Why not a comparison sort: a cloud's codes share most of their high bits (a 1 m cube at 5 mm uses
// about 24 of the 63), so sorting only the bytes that differ between the smallest and largest code
// takes 3–4 linear passes instead of log2(n) comparisons per element. Stability keeps equal codes in
// index order, which fixes the order of every later floating-point sum. Serial by design: the pass is
// memory-bound and the stages around it are the parallel ones.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "voxelize.hpp"

namespace contactfuse::kernels {

inline void radix_sort_by_code(std::vector<CodeIndex>& keys, std::vector<CodeIndex>& buffer) {
  const std::size_t n = keys.size();
  if (n < 2) return;
  std::uint64_t all_or = 0, all_and = ~std::uint64_t{0};
  for (const CodeIndex& k : keys) all_or |= k.code, all_and &= k.code;
  const std::uint64_t differing = all_or ^ all_and;  // bits that are not the same in every code
  buffer.resize(n);
  for (int shift = 0; shift < 64; shift += 8) {
    if (((differing >> shift) & 0xffU) == 0) continue;  // every key has the same byte here
    std::array<std::size_t, 256> count{};
    for (const CodeIndex& k : keys) ++count[(k.code >> shift) & 0xffU];
    std::size_t offset = 0;
    for (std::size_t& c : count) offset += std::exchange(c, offset);
    for (const CodeIndex& k : keys) buffer[count[(k.code >> shift) & 0xffU]++] = k;
    keys.swap(buffer);
  }
}

}  // namespace contactfuse::kernels
