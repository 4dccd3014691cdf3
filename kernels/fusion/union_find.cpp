#include "fusion/union_find.hpp"

#include <array>
#include <bit>
#include <algorithm>
#include <atomic>
#include <mutex>
#include <type_traits>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "grid/hash_index.hpp"
#include "grid/morton.hpp"
#include "blocking.hpp"
#include "grid/radix_sort.hpp"

namespace contactfuse::kernels {
namespace {

constexpr Blocking kBlocking = kUnionFindBlocking;

// Row-major keys (z, y, x) packed to the candidates' bounding box: each axis is offset by its minimum
// and takes just the bits its span needs (at most 21, so at most 63 in all). Sorting by the key puts
// every row of constant (y, z) in one contiguous run ordered by x, so neighbours are found by merging
// runs instead of probing a hash per neighbour; a small box packs into two or three bytes, so the radix
// sort makes two or three passes instead of five or six over 21-bit axes.
struct KeyLayout {
  std::int64_t min_x, min_y, min_z;
  std::int64_t span_y, span_z;  // max − min
  int bits_x, bits_y;
  std::uint64_t key(const VoxelIndex& k) const {
    const auto x = static_cast<std::uint64_t>(k.x - min_x), y = static_cast<std::uint64_t>(k.y - min_y),
               z = static_cast<std::uint64_t>(k.z - min_z);
    return (z << (bits_x + bits_y)) | (y << bits_x) | x;
  }
  std::uint64_t row_of(std::uint64_t key) const { return key >> bits_x; }
  std::uint64_t x_of(std::uint64_t key) const { return key & ((std::uint64_t{1} << bits_x) - 1); }
  std::int64_t y_of_row(std::uint64_t row) const { return static_cast<std::int64_t>(row & ((std::uint64_t{1} << bits_y) - 1)); }
  std::int64_t z_of_row(std::uint64_t row) const { return static_cast<std::int64_t>(row >> bits_y); }
  std::uint64_t row(std::int64_t y, std::int64_t z) const {
    return (static_cast<std::uint64_t>(z) << bits_y) | static_cast<std::uint64_t>(y);
  }
};

constexpr int bits_for(std::int64_t span) { return std::max(1, static_cast<int>(std::bit_width(static_cast<std::uint64_t>(span)))); }

/// Rows are looked up in a dense table indexed by the packed row when the box's rows are few next to
/// the voxels (the usual, compact case), else in a hash table.
constexpr std::size_t kDenseRowsPerVoxel = 8, kDenseRowsMin = 4096;

// Rows a voxel's forward neighbours lie in, as (dy, dz): with dx ∈ {−1, 0, 1} in each, plus (+1, 0, 0)
// in its own row, these are the 13 of the 26 neighbours after it in (z, y, x) order.
constexpr std::array<std::array<int, 2>, 4> kForwardRows{{{1, 0}, {-1, 1}, {0, 1}, {1, 1}}};

// kAtomic = false for the serial path: a lock-prefixed compare-and-swap costs ~20 cycles even when
// nobody else is looking, and it dominated small inputs.
template <bool kAtomic>
std::uint32_t load(std::span<std::uint32_t> parent, std::uint32_t x) {
  if constexpr (kAtomic) return std::atomic_ref<std::uint32_t>(parent[x]).load(std::memory_order_relaxed);
  return parent[x];
}

template <bool kAtomic>
bool replace(std::span<std::uint32_t> parent, std::uint32_t x, std::uint32_t expected, std::uint32_t desired) {
  if constexpr (kAtomic) {
    return std::atomic_ref<std::uint32_t>(parent[x]).compare_exchange_strong(expected, desired, std::memory_order_relaxed);
  }
  parent[x] = desired;
  return true;
}

template <bool kAtomic>
std::uint32_t find_root(std::span<std::uint32_t> parent, std::uint32_t x) {
  for (;;) {
    const std::uint32_t p = load<kAtomic>(parent, x);
    if (p == x) return x;
    const std::uint32_t gp = load<kAtomic>(parent, p);
    if (gp != p) replace<kAtomic>(parent, x, p, gp);  // path halving; losing the race is harmless
    x = gp;
  }
}

/// Serial union by size: shallow trees, so every find is a step or two. Which root survives does not
/// matter, the labels are the smallest index per component.
void unite_by_size(std::span<std::uint32_t> parent, std::span<std::uint32_t> size, std::uint32_t a, std::uint32_t b) {
  a = find_root<false>(parent, a);
  b = find_root<false>(parent, b);
  if (a == b) return;
  if (size[a] < size[b]) std::swap(a, b);
  parent[b] = a;
  size[a] += size[b];
}

template <bool kAtomic>
void unite(std::span<std::uint32_t> parent, std::uint32_t a, std::uint32_t b) {
  for (;;) {
    a = find_root<kAtomic>(parent, a);
    b = find_root<kAtomic>(parent, b);
    if (a == b) return;
    if (a < b) std::swap(a, b);  // link the larger root under the smaller
    if (replace<kAtomic>(parent, a, a, b)) return;
  }
}


}  // namespace

void label_26_connected(std::span<const std::uint64_t> codes, std::span<std::uint32_t> roots,
                        UnionFindScratch& scratch) {
  const std::size_t n = codes.size();
  if (n == 0) return;

  // 1. The candidates' bounding box, then sort by packed row-major key; keys[p].index is the input
  //    index of sorted position p.
  auto& keys = scratch.keys;
  keys.resize(n);
  // Min and max are order-independent: blocks merge their boxes in any order.
  VoxelIndex lo = decode_morton(codes[0]), hi = lo;
  std::mutex merge;
  for_blocks(kBlocking, n, [&](std::size_t begin, std::size_t end) {
    VoxelIndex l = decode_morton(codes[begin]), h = l;
    for (std::size_t i = begin; i < end; ++i) {
      const VoxelIndex c = decode_morton(codes[i]);
      l.x = std::min(l.x, c.x), l.y = std::min(l.y, c.y), l.z = std::min(l.z, c.z);
      h.x = std::max(h.x, c.x), h.y = std::max(h.y, c.y), h.z = std::max(h.z, c.z);
    }
    const std::lock_guard<std::mutex> lock(merge);
    lo.x = std::min(lo.x, l.x), lo.y = std::min(lo.y, l.y), lo.z = std::min(lo.z, l.z);
    hi.x = std::max(hi.x, h.x), hi.y = std::max(hi.y, h.y), hi.z = std::max(hi.z, h.z);
  });
  KeyLayout layout{lo.x, lo.y, lo.z, std::int64_t{hi.y} - lo.y, std::int64_t{hi.z} - lo.z,
                   bits_for(std::int64_t{hi.x} - lo.x), bits_for(std::int64_t{hi.y} - lo.y)};
  for_blocks(kBlocking, n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) keys[i] = {layout.key(decode_morton(codes[i])), static_cast<std::uint32_t>(i)};
  });
  radix_sort_by_code(keys, scratch.sort_buffer, scratch.sort_counts);

  // 2. Runs of equal (y, z): row_begin[r] .. row_begin[r + 1], and a table from row to run number.
  auto& row_begin = scratch.row_begin;
  row_begin.clear();
  for (std::size_t p = 0; p < n; ++p)
    if (p == 0 || layout.row_of(keys[p].code) != layout.row_of(keys[p - 1].code)) row_begin.push_back(static_cast<std::uint32_t>(p));
  const std::size_t rows = row_begin.size();
  row_begin.push_back(static_cast<std::uint32_t>(n));
  auto& row_keys = scratch.row_keys;
  auto& row_slots = scratch.row_slots;
  const std::uint64_t dense_size = (static_cast<std::uint64_t>(layout.span_z) + 1) << layout.bits_y;
  const bool dense = dense_size <= std::max<std::uint64_t>(kDenseRowsPerVoxel * n, kDenseRowsMin);
  if (dense) {
    row_slots.assign(dense_size, kNoSlot);
    for (std::size_t r = 0; r < rows; ++r) row_slots[layout.row_of(keys[row_begin[r]].code)] = static_cast<std::uint32_t>(r);
  } else {
    row_keys.assign(hash_index_capacity_for(rows), kNoMortonCode);  // packed rows < 2^42, never the sentinel
    row_slots.resize(row_keys.size());
    for (std::size_t r = 0; r < rows; ++r)
      hash_index_insert(row_keys, row_slots, layout.row_of(keys[row_begin[r]].code), static_cast<std::uint32_t>(r));
  }
  const auto find_row = [&](std::uint64_t row) {
    return dense ? row_slots[row] : hash_index_find(row_keys, row_slots, row);
  };

  // 3. Union over sorted positions: each row with itself (x + 1) and with its four forward rows, by a
  //    two-pointer merge over x. Rows are independent tasks; unions are lock-free.
  auto& parent = scratch.parent;
  parent.resize(n);
  for_blocks(kBlocking, n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) parent[p] = static_cast<std::uint32_t>(p);
  });
  auto& size = scratch.size;
  const auto join = [&]<bool kAtomic>(std::uint32_t a, std::uint32_t b, std::bool_constant<kAtomic>) {
    // Most pairs are joined already, and most nodes point straight at their root: equal parents
    // settle it without walking either path.
    if (load<kAtomic>(parent, a) == load<kAtomic>(parent, b)) return;
    if constexpr (kAtomic) {
      unite<true>(parent, a, b);
    } else {
      unite_by_size(parent, size, a, b);
    }
  };
  // x of each sorted position: the merge loops below read nothing else. 64-bit on purpose: a 32-bit
  // array may alias `parent`, and every union would then reload it (measured 30 % slower).
  auto& xs = scratch.xs;
  xs.resize(n);
  for (std::size_t p = 0; p < n; ++p) xs[p] = layout.x_of(keys[p].code);
  const auto join_row = [&]<bool kAtomic>(std::size_t r, std::bool_constant<kAtomic> atomic) {
    const std::uint32_t a0 = row_begin[r], a1 = row_begin[r + 1];
    for (std::uint32_t p = a0; p + 1 < a1; ++p)
      if (xs[p + 1] == xs[p] + 1) join(p, p + 1, atomic);
    const std::uint64_t row = layout.row_of(keys[a0].code);
    const std::int64_t y = layout.y_of_row(row), z = layout.z_of_row(row);
    for (const auto& [dy, dz] : kForwardRows) {
      const std::int64_t ny = y + dy, nz = z + dz;
      if (ny < 0 || ny > layout.span_y || nz > layout.span_z) continue;  // outside the box: no voxel there
      const std::uint32_t other = find_row(layout.row(ny, nz));
      if (other == kNoSlot) continue;
      std::uint32_t q = row_begin[other];
      const std::uint32_t q1 = row_begin[other + 1];
      for (std::uint32_t p = a0; p < a1 && q < q1; ++p) {
        const std::uint64_t x = xs[p];
        while (q < q1 && xs[q] + 1 < x) ++q;  // skip the other row's x < x − 1
        for (std::uint32_t s = q; s < q1 && xs[s] <= x + 1; ++s) join(p, s, atomic);
      }
    }
  };
  const bool parallel = n >= kUnionFindSerialCutoff && tbb::this_task_arena::max_concurrency() > 1;
  if (!parallel) {
    size.assign(n, 1);
    for (std::size_t r = 0; r < rows; ++r) join_row(r, std::false_type{});
  } else {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows, kUnionFindRowGrain), [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t r = range.begin(); r < range.end(); ++r) join_row(r, std::true_type{});
    });
  }

  // 4. Label each input by the smallest input index of its component (the answer is unique, so it
  //    does not depend on which root the unions happened to pick).
  auto& smallest = scratch.smallest;
  smallest.assign(n, kNoSlot);
  if (!parallel) {
    for (std::size_t p = 0; p < n; ++p) {
      std::uint32_t& s = smallest[find_root<false>(parent, static_cast<std::uint32_t>(p))];
      s = std::min(s, keys[p].index);
    }
    for (std::size_t p = 0; p < n; ++p) roots[keys[p].index] = smallest[find_root<false>(parent, static_cast<std::uint32_t>(p))];
    return;
  }
  for_blocks(kBlocking, n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      std::atomic_ref<std::uint32_t> s(smallest[find_root<true>(parent, static_cast<std::uint32_t>(p))]);
      std::uint32_t seen = s.load(std::memory_order_relaxed);
      while (keys[p].index < seen && !s.compare_exchange_weak(seen, keys[p].index, std::memory_order_relaxed)) {
      }
    }
  });
  for_blocks(kBlocking, n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p)
      roots[keys[p].index] = smallest[find_root<true>(parent, static_cast<std::uint32_t>(p))];
  });
}

}  // namespace contactfuse::kernels
