#include <map>
#include <queue>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "grid/morton.hpp"
#include "test_util.hpp"
#include "fusion/union_find.hpp"

namespace contactfuse::kernels {
namespace {

/// Serial reference: breadth-first search over the 26 neighbours in a std::set.
std::vector<std::uint32_t> reference_roots(const std::vector<std::uint64_t>& codes) {
  std::map<std::uint64_t, std::uint32_t> index;
  for (std::uint32_t i = 0; i < codes.size(); ++i) index[codes[i]] = i;
  std::vector<std::uint32_t> roots(codes.size(), ~0u);
  for (std::uint32_t start = 0; start < codes.size(); ++start) {
    if (roots[start] != ~0u) continue;
    std::vector<std::uint32_t> members{start};
    std::queue<std::uint32_t> frontier;
    frontier.push(start);
    roots[start] = start;
    while (!frontier.empty()) {
      const VoxelIndex k = decode_morton(codes[frontier.front()]);
      frontier.pop();
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = index.find(encode_morton(k.x + dx, k.y + dy, k.z + dz));
            if (it == index.end() || roots[it->second] != ~0u) continue;
            roots[it->second] = start;
            members.push_back(it->second);
            frontier.push(it->second);
          }
    }
    std::uint32_t smallest = start;
    for (const auto m : members) smallest = std::min(smallest, m);
    for (const auto m : members) roots[m] = smallest;
  }
  return roots;
}

std::vector<std::uint64_t> random_codes(std::size_t n, int extent, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> k(-extent, extent);
  std::set<std::uint64_t> unique;
  std::vector<std::uint64_t> codes;
  while (codes.size() < n) {
    const std::uint64_t c = encode_morton(k(rng), k(rng), k(rng));
    if (unique.insert(c).second) codes.push_back(c);
  }
  return codes;
}

TEST(UnionFind, CornerTouchingVoxelsJoinAndAGapSeparates) {
  const std::vector<std::uint64_t> codes{encode_morton(0, 0, 0), encode_morton(1, 1, 1), encode_morton(2, 0, 2),
                                         encode_morton(4, 0, 2), encode_morton(-1, -1, 0)};
  std::vector<std::uint32_t> roots(codes.size());
  label_26_connected(codes, roots);
  EXPECT_EQ(roots, (std::vector<std::uint32_t>{0, 0, 0, 3, 0}));
}

TEST(UnionFind, MatchesBreadthFirstReferenceOnRandomClutter) {
  for (const auto& [n, extent] : {std::pair{500, 20}, std::pair{20000, 40}, std::pair{30000, 200}}) {
    const auto codes = random_codes(static_cast<std::size_t>(n), extent, static_cast<std::uint64_t>(n));
    std::vector<std::uint32_t> roots(codes.size());
    test::in_arena(2, [&] { label_26_connected(codes, roots); });
    EXPECT_EQ(roots, reference_roots(codes)) << n << " voxels in ±" << extent;
  }
}

/// n distinct voxels at random in a box of sx × sy × sz voxels from (x0, y0, z0).
std::vector<std::uint64_t> box_codes(std::size_t n, int x0, int y0, int z0, int sx, int sy, int sz,
                                     std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> kx(0, sx - 1), ky(0, sy - 1), kz(0, sz - 1);
  std::set<std::uint64_t> unique;
  std::vector<std::uint64_t> codes;
  while (codes.size() < n) {
    const std::uint64_t c = encode_morton(x0 + kx(rng), y0 + ky(rng), z0 + kz(rng));
    if (unique.insert(c).second) codes.push_back(c);
  }
  return codes;
}

TEST(UnionFind, BitmaskAndMergeRowsMatchTheReferenceWithOneAndTwoThreads) {
  // Compact boxes take the bitmask rows: one word a row, rows of 2 to 7 words (runs and gaps across
  // word boundaries, at fills from sparse to nearly full), a box across the origin. Long sparse rows
  // take the merge. Each below and above the parallel cut-off.
  struct Box {
    std::size_t n;
    int x0, y0, z0, sx, sy, sz;
  };
  for (const Box& b :
       {Box{600, 0, 0, 0, 12, 12, 12}, Box{1500, 0, 0, 0, 12, 12, 12}, Box{3000, -150, -5, 3, 300, 10, 3},
        Box{8000, -150, -5, 3, 300, 10, 3}, Box{40000, -64, -20, -20, 128, 40, 40}, Box{30000, 5, 0, 0, 400, 20, 20},
        Box{3000, 0, 0, 0, 200000, 30, 30}, Box{30000, 0, 0, 0, 9000, 40, 40}}) {
    const auto codes = box_codes(b.n, b.x0, b.y0, b.z0, b.sx, b.sy, b.sz, b.n + static_cast<std::size_t>(b.sx));
    const auto want = reference_roots(codes);
    for (const int threads : {1, 2}) {
      std::vector<std::uint32_t> roots(codes.size());
      test::in_arena(threads, [&] { label_26_connected(codes, roots); });
      EXPECT_EQ(roots, want) << b.n << " voxels in " << b.sx << " x " << b.sy << " x " << b.sz << ", " << threads
                             << " threads";
    }
  }
}

TEST(UnionFind, SameLabelsWithOneAndTwoThreads) {
  const auto codes = random_codes(100000, 60, 9);
  std::vector<std::uint32_t> one(codes.size()), two(codes.size());
  test::in_arena(1, [&] { label_26_connected(codes, one); });
  test::in_arena(2, [&] { label_26_connected(codes, two); });
  EXPECT_EQ(one, two);
  EXPECT_GT(std::set<std::uint32_t>(one.begin(), one.end()).size(), 1u);
}

TEST(UnionFind, NeighboursAtTheEdgeOfTheGridDoNotWrap) {
  const auto lo = static_cast<std::int32_t>(kVoxelIndexMin), hi = static_cast<std::int32_t>(kVoxelIndexMax);
  const std::vector<std::uint64_t> codes{encode_morton(hi, 0, 0), encode_morton(lo, 0, 0), encode_morton(hi, hi, hi)};
  std::vector<std::uint32_t> roots(codes.size());
  label_26_connected(codes, roots);
  EXPECT_EQ(roots, (std::vector<std::uint32_t>{0, 1, 2}));
}

}  // namespace
}  // namespace contactfuse::kernels
