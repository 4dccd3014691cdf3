#include "union_find.hpp"

#include <array>
#include <atomic>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "hash_index.hpp"
#include "morton.hpp"

namespace contactfuse::kernels {
namespace {

constexpr std::size_t kGrain = 1024;

struct Offset {
  int dx, dy, dz;
};

// The 13 of the 26 neighbours that come "after" a voxel in (z, y, x) order: joining each voxel to
// these covers every adjacent pair exactly once.
constexpr std::array<Offset, 13> kForwardNeighbours = [] {
  std::array<Offset, 13> out{};
  std::size_t n = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (dz > 0 || (dz == 0 && (dy > 0 || (dy == 0 && dx > 0)))) out[n++] = {dx, dy, dz};
  return out;
}();

std::uint32_t find_root(std::span<std::uint32_t> parent, std::uint32_t x) {
  for (;;) {
    std::atomic_ref<std::uint32_t> px(parent[x]);
    std::uint32_t p = px.load(std::memory_order_relaxed);
    if (p == x) return x;
    std::uint32_t gp = std::atomic_ref<std::uint32_t>(parent[p]).load(std::memory_order_relaxed);
    if (gp != p) px.compare_exchange_weak(p, gp, std::memory_order_relaxed);  // path halving
    x = gp;
  }
}

void unite(std::span<std::uint32_t> parent, std::uint32_t a, std::uint32_t b) {
  for (;;) {
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a == b) return;
    if (a < b) std::swap(a, b);  // link the larger root under the smaller
    std::uint32_t expected = a;
    if (std::atomic_ref<std::uint32_t>(parent[a]).compare_exchange_strong(expected, b, std::memory_order_relaxed))
      return;
  }
}

template <class Body>
void for_range(std::size_t n, Body&& body) {
  if (n < kUnionFindSerialCutoff) {
    body(std::size_t{0}, n);
  } else {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
  }
}

}  // namespace

void label_26_connected(std::span<const std::uint64_t> codes, std::span<std::uint32_t> roots) {
  const std::size_t n = codes.size();
  std::vector<std::uint64_t> table_keys(hash_index_capacity_for(n), kNoMortonCode);
  std::vector<std::uint32_t> table_slots(table_keys.size());
  for_range(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      hash_index_insert_concurrent(table_keys, table_slots, codes[i], static_cast<std::uint32_t>(i));
      roots[i] = static_cast<std::uint32_t>(i);
    }
  });

  for_range(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const VoxelIndex k = decode_morton(codes[i]);
      for (const Offset& d : kForwardNeighbours) {
        const std::int64_t x = std::int64_t{k.x} + d.dx, y = std::int64_t{k.y} + d.dy, z = std::int64_t{k.z} + d.dz;
        if (!index_in_range(x) || !index_in_range(y) || !index_in_range(z)) continue;
        const std::uint32_t j = hash_index_find(
            table_keys, table_slots,
            encode_morton(static_cast<std::int32_t>(x), static_cast<std::int32_t>(y), static_cast<std::int32_t>(z)));
        if (j != kNoSlot) unite(roots, static_cast<std::uint32_t>(i), j);
      }
    }
  });

  for_range(n, [&](std::size_t begin, std::size_t end) {
    // Every union has finished: this only shortens paths, concurrent readers see a parent or the root.
    for (std::size_t i = begin; i < end; ++i) {
      const std::uint32_t root = find_root(roots, static_cast<std::uint32_t>(i));
      std::atomic_ref<std::uint32_t>(roots[i]).store(root, std::memory_order_relaxed);
    }
  });
}

}  // namespace contactfuse::kernels

