#include "fusion/union_find.hpp"

#include <array>
#include <bit>
#include <algorithm>
#include <atomic>
#include <mutex>
#include <type_traits>
#include <vector>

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
  std::int64_t y_of_row(std::uint64_t row) const {
    return static_cast<std::int64_t>(row & ((std::uint64_t{1} << bits_y) - 1));
  }
  std::int64_t z_of_row(std::uint64_t row) const { return static_cast<std::int64_t>(row >> bits_y); }
  std::uint64_t row(std::int64_t y, std::int64_t z) const {
    return (static_cast<std::uint64_t>(z) << bits_y) | static_cast<std::uint64_t>(y);
  }
};

/// A voxel index as three biased 21-bit fields (x low): decoded once, read by both paths.
constexpr std::uint64_t pack_index(const VoxelIndex& k) {
  const auto u = [](std::int32_t v) { return static_cast<std::uint64_t>(std::int64_t{v} + kMortonBias); };
  return u(k.x) | (u(k.y) << 21) | (u(k.z) << 42);
}
constexpr VoxelIndex unpack_index(std::uint64_t p) {
  const auto s = [](std::uint64_t u) {
    return static_cast<std::int32_t>(static_cast<std::int64_t>(u & 0x1fffffULL) -
                                     static_cast<std::int64_t>(kMortonBias));
  };
  return {s(p), s(p >> 21), s(p >> 42)};
}

constexpr int bits_for(std::int64_t span) {
  return std::max(1, static_cast<int>(std::bit_width(static_cast<std::uint64_t>(span))));
}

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
    return std::atomic_ref<std::uint32_t>(parent[x]).compare_exchange_strong(expected, desired,
                                                                             std::memory_order_relaxed);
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

/// Joins a's and b's components (by size when serial). Inline: out of line, small boxes ran 5 % slower.
template <bool kAtomic>
inline void join(std::span<std::uint32_t> parent, std::span<std::uint32_t> size, std::uint32_t a, std::uint32_t b) {
  // Most pairs are joined already, and most nodes point straight at their root: equal parents
  // settle it without walking either path.
  if (load<kAtomic>(parent, a) == load<kAtomic>(parent, b)) return;
  if constexpr (kAtomic) {
    unite<true>(parent, a, b);
  } else {
    unite_by_size(parent, size, a, b);
  }
}

/// The dense path is taken when the box's bit grid takes at most this many 64-bit words a voxel:
/// compact clusters and clutter (the bench's cluttered sets at fill 0.3 take 0.05–0.3). Measured
/// crossovers, random voxels in a cube, 1 thread: 1e5 voxels, dense ×1.6 faster at 2 words a voxel
/// (fill 0.008) and even at 3 (fill 0.005); 300 voxels, even at 0.75 (fill 0.1), dense ×1.4 slower at
/// 1.2 (fill 0.05). Each row costs a visit of its four forward rows, which small sets cannot amortise.
constexpr std::uint64_t kDenseWordsPerVoxelSmall = 1, kDenseWordsPerVoxelLarge = 3;
constexpr std::size_t kDenseLargeFrom = 16384;  // voxels

/// Runs join_row(row, atomic) over every row: serially with plain unions by size over `nodes` nodes,
/// or in parallel tasks of kUnionFindRowGrain rows with lock-free unions. Both paths use it.
template <class JoinRow>
void join_all_rows(std::size_t rows, std::size_t nodes, bool parallel, std::vector<std::uint32_t>& size,
                   JoinRow&& join_row) {
  if (!parallel) {
    size.assign(nodes, 1);
    for (std::size_t row = 0; row < rows; ++row) join_row(row, std::false_type{});
    return;
  }
  parallel_range(rows, kUnionFindRowGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t row = begin; row < end; ++row) join_row(row, std::true_type{});
  });
}

/// Sizes parent to `nodes` nodes, each its own root.
void make_singletons(std::vector<std::uint32_t>& parent, std::size_t nodes) {
  parent.resize(nodes);
  for_blocks(kBlocking, nodes, [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r) parent[r] = static_cast<std::uint32_t>(r);
  });
}

/// Bits set in x, inlined: baseline x86-64 has no popcount instruction, and std::popcount there is a
/// call into libgcc, which took a fifth of the dense path's time (perf, cluttered 1e6).
constexpr int popcount64(std::uint64_t x) {
  x -= (x >> 1) & 0x5555555555555555ULL;
  x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0fULL;
  return static_cast<int>((x * 0x0101010101010101ULL) >> 56);
}
static_assert(popcount64(0) == 0 && popcount64(~std::uint64_t{0}) == 64 && popcount64(0x8000000000000001ULL) == 2);

/// The box as a bit grid, row-major (z, y, x), rows of `words` 64-bit words; a run is a maximal set of
/// consecutive x in a row, numbered in grid order. id(row, x) is one popcount away: runs started in
/// the words before x's, plus those started in its word up to x, minus one.
struct RunGrid {
  const std::uint64_t* bits;  // voxel present
  const std::uint64_t* starts;  // run starts here: bit set and x − 1 not
  const std::uint32_t* rank;  // runs started before each word, in grid order
  std::size_t words;
  bool test(std::size_t row, std::uint64_t x) const {
    return (x >> 6) < words && ((bits[row * words + (x >> 6)] >> (x & 63)) & 1) != 0;
  }
  std::uint32_t id(std::size_t row, std::uint64_t x) const {
    return id_at((static_cast<std::uint64_t>(row * words) << 6) + x);
  }
  /// Run of grid bit b (precondition: set).
  std::uint32_t id_at(std::uint64_t b) const {
    const std::size_t w = static_cast<std::size_t>(b >> 6);
    const std::uint64_t upto = starts[w] & (~std::uint64_t{0} >> (63 - (b & 63)));
    return rank[w] + static_cast<std::uint32_t>(popcount64(upto)) - 1;
  }
};

/// Calls on_pair(run of row a, run of row b) at least once for every pair of runs that touch (x
/// within 1 of each other: 26-adjacency between neighbouring rows), and only for such pairs. With
/// O = a ∧ dilate(b), the a voxels next to a b voxel: a run of b touching a stretch [s, e] of O either
/// starts in [s, e + 1] — (ii) pairs it with the a voxel at its start, or the one before — or holds
/// s − 1 — (i) pairs the stretch's first voxel with s − 1. Bit operations per word, a branch per
/// pair of runs, not per voxel.
template <class OnPair>
void touching_runs(const RunGrid& g, std::size_t a, std::size_t b, OnPair&& on_pair) {
  const std::uint64_t* ma = g.bits + a * g.words;
  const std::uint64_t* mb = g.bits + b * g.words;
  std::uint64_t o_prev = 0;
  for (std::size_t w = 0; w < g.words; ++w) {
    const std::uint64_t bw = mb[w], b_prev = w > 0 ? mb[w - 1] : 0, b_next = w + 1 < g.words ? mb[w + 1] : 0;
    const std::uint64_t o = ma[w] & (bw | (bw << 1) | (bw >> 1) | (b_prev >> 63) | (b_next << 63));
    const std::uint64_t o_left = (o << 1) | (o_prev >> 63);  // bit x: x − 1 is in O
    o_prev = o;
    if ((o | o_left) == 0) continue;
    const std::uint64_t base = static_cast<std::uint64_t>(w) << 6;
    const std::uint64_t b_left = (bw << 1) | (b_prev >> 63);  // bit x: x − 1 is in b
    for (std::uint64_t t = o & ~o_left & b_left; t != 0; t &= t - 1) {  // (i)
      const std::uint64_t x = base + static_cast<std::uint64_t>(std::countr_zero(t));
      on_pair(g.id(a, x), g.id(b, x - 1));
    }
    const std::uint64_t b_starts = bw & ~b_left;
    for (std::uint64_t t = b_starts & (o | o_left); t != 0; t &= t - 1) {  // (ii)
      const int bit = std::countr_zero(t);
      const std::uint64_t x = base + static_cast<std::uint64_t>(bit);
      on_pair(g.id(a, ((o >> bit) & 1) != 0 ? x : x - 1), g.id(b, x));
    }
  }
}

/// Replaces each voxel's packed index by its grid bit: row · 64 · words + x, row y + sy · z from lo.
void grid_bit_of_each_voxel(std::span<std::uint64_t> bit_of, const VoxelIndex& lo, std::uint64_t sy,
                            std::size_t words) {
  for_blocks(kBlocking, bit_of.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const VoxelIndex k = unpack_index(bit_of[i]);
      const auto row = static_cast<std::uint64_t>(std::int64_t{k.z} - lo.z) * sy +
                       static_cast<std::uint64_t>(std::int64_t{k.y} - lo.y);
      bit_of[i] = (row * words << 6) + static_cast<std::uint64_t>(std::int64_t{k.x} - lo.x);
    }
  });
}

/// Clears the grid to `total_words` words, then sets each voxel's bit.
void set_grid_bits(std::span<const std::uint64_t> bit_of, std::size_t total_words, std::vector<std::uint64_t>& grid) {
  grid.assign(total_words, 0);
  for (std::size_t i = 0; i < bit_of.size(); ++i) grid[bit_of[i] >> 6] |= std::uint64_t{1} << (bit_of[i] & 63);
}

/// Marks the run starts in each grid word and counts the runs before it; returns the number of runs.
std::uint32_t mark_run_starts(std::span<const std::uint64_t> grid, std::size_t words,
                              std::vector<std::uint64_t>& starts, std::vector<std::uint32_t>& rank) {
  const std::size_t total = grid.size();
  starts.resize(total), rank.resize(total);
  std::uint32_t runs = 0;
  for (std::size_t w = 0; w < total; ++w) {
    const std::uint64_t carry = w % words != 0 ? grid[w - 1] >> 63 : 0;
    starts[w] = grid[w] & ~((grid[w] << 1) | carry);
    rank[w] = runs;
    runs += static_cast<std::uint32_t>(popcount64(starts[w]));
  }
  return runs;
}

/// Joins the runs of grid row `row` (of sy × sz rows) to the runs they touch in its four forward rows.
template <bool kAtomic>
void join_grid_row(const RunGrid& g, std::uint64_t sy, std::uint64_t sz, std::size_t row,
                   std::span<std::uint32_t> parent, std::span<std::uint32_t> size) {
  const std::uint64_t y = row % sy, z = row / sy;
  for (const auto& [dy, dz] : kForwardRows) {
    if ((dy < 0 && y == 0) || (dy > 0 && y + 1 == sy) || (dz > 0 && z + 1 == sz)) continue;  // outside the box
    const std::size_t other = static_cast<std::size_t>((z + static_cast<std::uint64_t>(dz)) * sy + y +
                                                       static_cast<std::uint64_t>(static_cast<std::int64_t>(dy)));
    touching_runs(g, row, other, [&](std::uint32_t a, std::uint32_t b) { join<kAtomic>(parent, size, a, b); });
  }
}

/// Sets each voxel's run, from its grid bit.
void run_of_each_voxel(const RunGrid& g, std::span<const std::uint64_t> bit_of, std::vector<std::uint32_t>& run_of) {
  const std::size_t n = bit_of.size();
  run_of.resize(n);
  for_blocks(kBlocking, n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) run_of[i] = g.id_at(bit_of[i]);
  });
}

/// Sets each run's root, walking up parent without changing it.
void root_of_each_run(std::span<const std::uint32_t> parent, std::vector<std::uint32_t>& root_of) {
  const std::size_t runs = parent.size();
  root_of.resize(runs);
  for_blocks(kBlocking, runs, [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r) {
      std::uint32_t root = static_cast<std::uint32_t>(r);
      while (parent[root] != root) root = parent[root];
      root_of[r] = root;
    }
  });
}

/// Sets roots[i] to the smallest voxel index in voxel i's component (the root of its run, run_of[i]).
void label_by_smallest_voxel(std::span<const std::uint32_t> run_of, std::span<const std::uint32_t> root_of,
                             std::vector<std::uint32_t>& smallest, std::span<std::uint32_t> roots, bool parallel) {
  const std::size_t n = run_of.size();
  smallest.assign(root_of.size(), kNoSlot);
  if (!parallel) {
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t& m = smallest[root_of[run_of[i]]];
      m = std::min(m, static_cast<std::uint32_t>(i));
    }
    for (std::size_t i = 0; i < n; ++i) roots[i] = smallest[root_of[run_of[i]]];
    return;
  }
  for_blocks(kBlocking, n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      std::atomic_ref<std::uint32_t> m(smallest[root_of[run_of[i]]]);
      std::uint32_t seen = m.load(std::memory_order_relaxed);
      while (i < seen && !m.compare_exchange_weak(seen, static_cast<std::uint32_t>(i), std::memory_order_relaxed)) {
      }
    }
  });
  for_blocks(kBlocking, n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) roots[i] = smallest[root_of[run_of[i]]];
  });
}

/// Labels through the box's bit grid (see kDenseWordsPerVoxelLarge): no sort and no row table. Unions
/// join runs, not voxels, so a full row is one node; then each voxel takes its run's label.
void label_dense_box(std::span<std::uint32_t> roots, UnionFindScratch& scratch, const VoxelIndex& lo,
                     const VoxelIndex& hi, bool parallel) {
  const auto sx = static_cast<std::uint64_t>(std::int64_t{hi.x} - lo.x + 1);
  const auto sy = static_cast<std::uint64_t>(std::int64_t{hi.y} - lo.y + 1);
  const auto sz = static_cast<std::uint64_t>(std::int64_t{hi.z} - lo.z + 1);
  const std::size_t words = static_cast<std::size_t>((sx + 63) >> 6), rows = static_cast<std::size_t>(sy * sz);

  // 1. Each voxel's bit (row · 64 · words + x), in place of its packed index, and the grid. Bits are
  //    set serially: the grid is a few hundred kB for a million voxels, so the scattered writes stay
  //    in cache.
  auto& bit_of = scratch.xs;
  grid_bit_of_each_voxel(bit_of, lo, sy, words);
  auto& grid = scratch.row_keys;  // reused: the sort path's row hash is not needed here
  set_grid_bits(bit_of, words * rows, grid);

  // 2. Run starts per word (a run may continue from the word before, in the same row), and the runs
  //    started before each word: one prefix over the grid, in grid order.
  const std::uint32_t runs = mark_run_starts(grid, words, scratch.run_starts, scratch.run_rank);
  const RunGrid g{grid.data(), scratch.run_starts.data(), scratch.run_rank.data(), words};

  // 3. Union over runs: each row with its four forward rows (the rows of the 13 forward neighbours;
  //    its own row needs nothing, a run is one node). Rows are independent tasks; unions lock-free.
  auto& parent = scratch.parent;
  make_singletons(parent, runs);
  auto& size = scratch.size;
  join_all_rows(rows, runs, parallel, size, [&]<bool kAtomic>(std::size_t row, std::bool_constant<kAtomic>) {
    join_grid_row<kAtomic>(g, sy, sz, row, parent, size);
  });

  // 4. Each voxel's run, then the smallest input index per component (unique: the same for either
  //    path, any thread count and any schedule).
  auto& run_of = scratch.row_begin;  // reused
  run_of_each_voxel(g, bit_of, run_of);
  // Every run's root first (one pass in run order; parent is only read), so that a voxel's label is
  // two loads instead of a walk up its tree.
  auto& root_of = scratch.run_root;
  root_of_each_run(parent, root_of);
  label_by_smallest_voxel(run_of, root_of, scratch.smallest, roots, parallel);
}

/// The candidates' bounding box, corners included.
struct Box {
  VoxelIndex lo, hi;
};

/// Decodes each code into cells (packed, see pack_index) and returns the voxels' bounding box.
Box decode_and_bound(std::span<const std::uint64_t> codes, std::span<std::uint64_t> cells) {
  VoxelIndex lo = decode_morton(codes[0]), hi = lo;
  std::mutex merge;
  // Min and max are order-independent: blocks merge their boxes in any order.
  for_blocks(kBlocking, codes.size(), [&](std::size_t begin, std::size_t end) {
    VoxelIndex l = decode_morton(codes[begin]), h = l;
    for (std::size_t i = begin; i < end; ++i) {
      const VoxelIndex c = decode_morton(codes[i]);
      cells[i] = pack_index(c);
      l.x = std::min(l.x, c.x), l.y = std::min(l.y, c.y), l.z = std::min(l.z, c.z);
      h.x = std::max(h.x, c.x), h.y = std::max(h.y, c.y), h.z = std::max(h.z, c.z);
    }
    const std::lock_guard<std::mutex> lock(merge);
    lo.x = std::min(lo.x, l.x), lo.y = std::min(lo.y, l.y), lo.z = std::min(lo.z, l.z);
    hi.x = std::max(hi.x, h.x), hi.y = std::max(hi.y, h.y), hi.z = std::max(hi.z, h.z);
  });
  return {lo, hi};
}

/// Whether the box's bit grid is small enough next to the n voxels for the dense path.
bool takes_dense_path(const Box& box, std::size_t n) {
  const auto span = [](std::int32_t a, std::int32_t b) { return static_cast<std::uint64_t>(std::int64_t{b} - a + 1); };
  const std::uint64_t words = (span(box.lo.x, box.hi.x) + 63) >> 6;
  // words × rows, each factor < 2^21: no overflow in 64 bits.
  const std::uint64_t per_voxel = n < kDenseLargeFrom ? kDenseWordsPerVoxelSmall : kDenseWordsPerVoxelLarge;
  return words * span(box.lo.y, box.hi.y) * span(box.lo.z, box.hi.z) <= per_voxel * n;
}

/// The row-major key layout packed to the box.
KeyLayout key_layout_of(const Box& box) {
  const VoxelIndex& lo = box.lo;
  const VoxelIndex& hi = box.hi;
  return {lo.x,
          lo.y,
          lo.z,
          std::int64_t{hi.y} - lo.y,
          std::int64_t{hi.z} - lo.z,
          bits_for(std::int64_t{hi.x} - lo.x),
          bits_for(std::int64_t{hi.y} - lo.y)};
}

/// Sets keys[i] to cell i's key and input index, then sorts them by key.
void sort_by_key(std::span<const std::uint64_t> cells, const KeyLayout& layout, std::vector<CodeIndex>& keys,
                 std::vector<CodeIndex>& sort_buffer, RadixBlockCounts& sort_counts) {
  for_blocks(kBlocking, keys.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      keys[i] = {layout.key(unpack_index(cells[i])), static_cast<std::uint32_t>(i)};
  });
  radix_sort_by_code(keys, sort_buffer, sort_counts);
}

/// Fills row_begin with each row's first sorted position, then n; returns the number of rows.
std::size_t find_row_begins(std::span<const CodeIndex> keys, const KeyLayout& layout,
                            std::vector<std::uint32_t>& row_begin) {
  const std::size_t n = keys.size();
  row_begin.clear();
  for (std::size_t p = 0; p < n; ++p)
    if (p == 0 || layout.row_of(keys[p].code) != layout.row_of(keys[p - 1].code))
      row_begin.push_back(static_cast<std::uint32_t>(p));
  const std::size_t rows = row_begin.size();
  row_begin.push_back(static_cast<std::uint32_t>(n));
  return rows;
}

/// Packed row → row number (kNoSlot if empty): a dense table over the box's rows, or a hash table.
struct RowTable {
  std::span<const std::uint64_t> keys;  // the hash table's packed rows; unused when dense
  std::span<const std::uint32_t> slots;
  bool dense;
  std::uint32_t find(std::uint64_t row) const { return dense ? slots[row] : hash_index_find(keys, slots, row); }
};

/// Fills the table from each row's packed row to its row number (see kDenseRowsPerVoxel).
RowTable index_rows(std::span<const CodeIndex> keys, std::span<const std::uint32_t> row_begin, const KeyLayout& layout,
                    std::vector<std::uint64_t>& row_keys, std::vector<std::uint32_t>& row_slots) {
  const std::size_t n = keys.size(), rows = row_begin.size() - 1;  // row_begin ends with n
  const std::uint64_t dense_size = (static_cast<std::uint64_t>(layout.span_z) + 1) << layout.bits_y;
  const bool dense = dense_size <= std::max<std::uint64_t>(kDenseRowsPerVoxel * n, kDenseRowsMin);
  if (dense) {
    row_slots.assign(dense_size, kNoSlot);
    for (std::size_t r = 0; r < rows; ++r)
      row_slots[layout.row_of(keys[row_begin[r]].code)] = static_cast<std::uint32_t>(r);
  } else {
    row_keys.assign(hash_index_capacity_for(rows), kNoMortonCode);  // packed rows < 2^42, never the sentinel
    row_slots.resize(row_keys.size());
    for (std::size_t r = 0; r < rows; ++r)
      hash_index_insert(row_keys, row_slots, layout.row_of(keys[row_begin[r]].code), static_cast<std::uint32_t>(r));
  }
  return {row_keys, row_slots, dense};
}

/// Sets the x of each sorted position.
void x_of_each_position(std::span<const CodeIndex> keys, const KeyLayout& layout, std::vector<std::uint64_t>& xs) {
  const std::size_t n = keys.size();
  xs.resize(n);
  for (std::size_t p = 0; p < n; ++p) xs[p] = layout.x_of(keys[p].code);
}

/// The sorted path's rows: row r is sorted positions row_begin[r] .. row_begin[r + 1], p at x = xs[p].
struct SortedRows {
  std::span<const std::uint32_t> row_begin;
  std::span<const std::uint64_t> xs;
  std::span<const CodeIndex> keys;
  KeyLayout layout;
  RowTable table;
};

/// Joins each position p of row [a0, a1) to p + 1 when that is at x + 1: its forward neighbour in the row.
template <bool kAtomic>
void join_along_row(std::span<const std::uint64_t> xs, std::uint32_t a0, std::uint32_t a1,
                    std::span<std::uint32_t> parent, std::span<std::uint32_t> size) {
  for (std::uint32_t p = a0; p + 1 < a1; ++p)
    if (xs[p + 1] == xs[p] + 1) join<kAtomic>(parent, size, p, p + 1);
}

/// Joins each position of row [a0, a1) to those of row [q, q1) within 1 in x: a two-pointer merge over x.
template <bool kAtomic>
void join_rows_by_merge(std::span<const std::uint64_t> xs, std::uint32_t a0, std::uint32_t a1, std::uint32_t q,
                        std::uint32_t q1, std::span<std::uint32_t> parent, std::span<std::uint32_t> size) {
  for (std::uint32_t p = a0; p < a1 && q < q1; ++p) {
    const std::uint64_t x = xs[p];
    while (q < q1 && xs[q] + 1 < x) ++q;  // skip the other row's x < x − 1
    for (std::uint32_t s = q; s < q1 && xs[s] <= x + 1; ++s) join<kAtomic>(parent, size, p, s);
  }
}

/// Joins the positions of row r to their 13 forward neighbours: along the row, then in its 4 forward rows.
template <bool kAtomic>
void join_sorted_row(const SortedRows& sorted, std::size_t r, std::span<std::uint32_t> parent,
                     std::span<std::uint32_t> size) {
  const KeyLayout& layout = sorted.layout;
  const std::uint32_t a0 = sorted.row_begin[r], a1 = sorted.row_begin[r + 1];
  join_along_row<kAtomic>(sorted.xs, a0, a1, parent, size);
  const std::uint64_t row = layout.row_of(sorted.keys[a0].code);
  const std::int64_t y = layout.y_of_row(row), z = layout.z_of_row(row);
  for (const auto& [dy, dz] : kForwardRows) {
    const std::int64_t ny = y + dy, nz = z + dz;
    if (ny < 0 || ny > layout.span_y || nz > layout.span_z) continue;  // outside the box: no voxel there
    const std::uint32_t other = sorted.table.find(layout.row(ny, nz));
    if (other == kNoSlot) continue;
    join_rows_by_merge<kAtomic>(sorted.xs, a0, a1, sorted.row_begin[other], sorted.row_begin[other + 1], parent, size);
  }
}

/// Sets roots[keys[p].index] to the smallest input index in sorted position p's component.
void label_by_smallest_input(std::span<const CodeIndex> keys, std::span<std::uint32_t> parent,
                             std::vector<std::uint32_t>& smallest, std::span<std::uint32_t> roots, bool parallel) {
  const std::size_t n = keys.size();
  smallest.assign(n, kNoSlot);
  if (!parallel) {
    for (std::size_t p = 0; p < n; ++p) {
      std::uint32_t& s = smallest[find_root<false>(parent, static_cast<std::uint32_t>(p))];
      s = std::min(s, keys[p].index);
    }
    for (std::size_t p = 0; p < n; ++p)
      roots[keys[p].index] = smallest[find_root<false>(parent, static_cast<std::uint32_t>(p))];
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

}  // namespace

void label_26_connected(std::span<const std::uint64_t> codes, std::span<std::uint32_t> roots,
                        UnionFindScratch& scratch) {
  const std::size_t n = codes.size();
  if (n == 0) return;

  // 1. The candidates' bounding box, then sort by packed row-major key; keys[p].index is the input
  //    index of sorted position p.
  auto& keys = scratch.keys;
  keys.resize(n);
  // Each index is decoded once, into cells (packed), for the path below to read.
  auto& cells = scratch.xs;
  cells.resize(n);
  const Box box = decode_and_bound(codes, cells);
  const bool parallel = n >= kUnionFindSerialCutoff && max_concurrency() > 1;
  if (takes_dense_path(box, n)) return label_dense_box(roots, scratch, box.lo, box.hi, parallel);
  const KeyLayout layout = key_layout_of(box);
  sort_by_key(cells, layout, keys, scratch.sort_buffer, scratch.sort_counts);

  // 2. Runs of equal (y, z): row_begin[r] .. row_begin[r + 1], and a table from row to run number.
  auto& row_begin = scratch.row_begin;
  const std::size_t rows = find_row_begins(keys, layout, row_begin);
  const RowTable table = index_rows(keys, row_begin, layout, scratch.row_keys, scratch.row_slots);

  // 3. Union over sorted positions: each row with itself (x + 1) and with its four forward rows, by a
  //    two-pointer merge over x. Rows are independent tasks; unions are lock-free.
  auto& parent = scratch.parent;
  make_singletons(parent, n);
  // x of each sorted position: the merge loops below read nothing else. 64-bit on purpose: a 32-bit
  // array may alias `parent`, and every union would then reload it (measured 30 % slower).
  auto& xs = scratch.xs;
  x_of_each_position(keys, layout, xs);
  const SortedRows sorted{row_begin, xs, keys, layout, table};
  auto& size = scratch.size;
  join_all_rows(rows, n, parallel, size, [&]<bool kAtomic>(std::size_t r, std::bool_constant<kAtomic>) {
    join_sorted_row<kAtomic>(sorted, r, parent, size);
  });

  // 4. Label each input by the smallest input index of its component (the answer is unique, so it
  //    does not depend on which root the unions happened to pick).
  label_by_smallest_input(keys, parent, scratch.smallest, roots, parallel);
}

}  // namespace contactfuse::kernels
