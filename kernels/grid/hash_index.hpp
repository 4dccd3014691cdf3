// kernels/hash_index — open-addressing map from Morton code to a dense slot number, over caller-owned
// arrays (the Morton hash grid's index).
//
//   hash_index_capacity_for(n)            power of two with load ≤ 1/2 for n keys
//   hash_index_find(keys, slots, code)    slot, or kNoSlot
//   hash_index_insert(keys, slots, code, slot)     serial insert (code must be absent)
//
// `keys` holds kNoMortonCode in empty cells. Linear probing from a mixed (splitmix64) hash of the
// code. The table never deletes: the owner rebuilds it when it compacts its slots.
#pragma once

#include <cstdint>
#include <span>

#include "grid/morton.hpp"

namespace contactfuse::kernels {

inline constexpr std::uint32_t kNoSlot = ~std::uint32_t{0};

constexpr std::size_t hash_index_capacity_for(std::size_t n) {
  std::size_t capacity = 16;
  while (capacity < 2 * n) capacity <<= 1;
  return capacity;
}

/// Cell where the probe for `code` starts; `mask` = capacity − 1. The finaliser of splitmix64: codes of
/// neighbouring voxels differ in a few low bits in regular patterns, which a single multiply maps to
/// regularly spaced cells that linear probing then strings together into long runs.
constexpr std::size_t hash_index_home(std::uint64_t code, std::size_t mask) {
  code ^= code >> 30;
  code *= 0xbf58476d1ce4e5b9ULL;
  code ^= code >> 27;
  code *= 0x94d049bb133111ebULL;
  code ^= code >> 31;
  return static_cast<std::size_t>(code) & mask;
}

inline std::uint32_t hash_index_find(std::span<const std::uint64_t> keys, std::span<const std::uint32_t> slots,
                                     std::uint64_t code) {
  const std::size_t mask = keys.size() - 1;
  for (std::size_t i = hash_index_home(code, mask);; i = (i + 1) & mask) {
    const std::uint64_t k = keys[i];
    if (k == code) return slots[i];
    if (k == kNoMortonCode) return kNoSlot;
  }
}

inline void hash_index_insert(std::span<std::uint64_t> keys, std::span<std::uint32_t> slots, std::uint64_t code,
                              std::uint32_t slot) {
  const std::size_t mask = keys.size() - 1;
  std::size_t i = hash_index_home(code, mask);
  while (keys[i] != kNoMortonCode) i = (i + 1) & mask;
  keys[i] = code;
  slots[i] = slot;
}

}  // namespace contactfuse::kernels
