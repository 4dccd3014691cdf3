// kernels/radix_sort — stable LSD radix sort of (Morton code, index) pairs by code.
//
//   radix_sort_by_code(keys, buffer)
//
// Precondition: keys.size() < 2^32. Why not a comparison sort: a cloud's codes share most of their
// high bits (a 1 m cube at 5 mm uses about 24 of the 63), so sorting only the bytes that differ
// between the smallest and largest code takes 3–4 linear passes instead of log2(n) comparisons per
// element. Byte digits: 11-bit digits save a pass but scatter into 2048 places, which measured slower
// on 1e6 keys. Stability keeps equal codes in
// index order, which fixes the order of every later floating-point sum. Serial by design: the pass is
// memory-bound and the stages around it are the parallel ones.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "grid/voxelize.hpp"

namespace contactfuse::kernels {

namespace detail {
template <int kDigits>
inline void histogram(const std::vector<CodeIndex>& keys, const std::array<int, 8>& digits,
                      std::array<std::array<std::uint32_t, 256>, 8>& count) {
  std::array<int, kDigits> shift;
  for (int d = 0; d < kDigits; ++d) shift[static_cast<std::size_t>(d)] = 8 * digits[static_cast<std::size_t>(d)];
  for (const CodeIndex& k : keys)
    for (int d = 0; d < kDigits; ++d) ++count[static_cast<std::size_t>(d)][(k.code >> shift[static_cast<std::size_t>(d)]) & 0xffU];
}
}  // namespace detail

inline void radix_sort_by_code(std::vector<CodeIndex>& keys, std::vector<CodeIndex>& buffer) {
  const std::size_t n = keys.size();
  if (n < 2) return;
  // First the bits that differ between codes, then histograms of just those bytes: a small or
  // packed key set needs two or three, and zeroing all eight 256-entry tables cost more than sorting
  // a 40-point cloud.
  std::uint64_t all_or = 0, all_and = ~std::uint64_t{0};
  for (const CodeIndex& k : keys) all_or |= k.code, all_and &= k.code;
  const std::uint64_t differing = all_or ^ all_and;
  std::array<int, 8> digits{};
  int used = 0;
  for (int b = 0; b < 8; ++b)
    if (((differing >> (8 * b)) & 0xffU) != 0) digits[static_cast<std::size_t>(used++)] = b;
  if (used == 0) return;  // all codes equal: already in order
  std::array<std::array<std::uint32_t, 256>, 8> count;
  for (int d = 0; d < used; ++d) count[static_cast<std::size_t>(d)].fill(0);
  switch (used) {  // a fixed trip count per key unrolls: a runtime one measured 7 % slower at 1e6 keys
    case 1: detail::histogram<1>(keys, digits, count); break;
    case 2: detail::histogram<2>(keys, digits, count); break;
    case 3: detail::histogram<3>(keys, digits, count); break;
    case 4: detail::histogram<4>(keys, digits, count); break;
    case 5: detail::histogram<5>(keys, digits, count); break;
    case 6: detail::histogram<6>(keys, digits, count); break;
    case 7: detail::histogram<7>(keys, digits, count); break;
    default: detail::histogram<8>(keys, digits, count); break;
  }
  buffer.resize(n);
  for (int d = 0; d < used; ++d) {
    const int shift = 8 * digits[static_cast<std::size_t>(d)];
    auto& offset = count[static_cast<std::size_t>(d)];
    std::uint32_t sum = 0;
    for (std::uint32_t& c : offset) sum += std::exchange(c, sum);
    for (const CodeIndex& k : keys) buffer[offset[(k.code >> shift) & 0xffU]++] = k;
    keys.swap(buffer);
  }
}

}  // namespace contactfuse::kernels
