#include "generators/point_clusters.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

#include "grid/hash_index.hpp"

namespace contactfuse {
namespace {

constexpr int kAxisBits = 21;
constexpr std::int64_t kAxisCells = std::int64_t{1} << kAxisBits;

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];  // path halving
  return x;
}

}  // namespace

PointCloudSoA largest_cluster(const PointCloudSoA& c, double gap) {
  const std::size_t n = c.size();
  if (gap <= 0 || n < 2) return c;
  // Cubes of gap / 2: their diagonal is 0.87 gap, so the points of one cube are connected.
  const double cube = gap / 2;
  const double x0 = *std::min_element(c.x.begin(), c.x.end()), y0 = *std::min_element(c.y.begin(), c.y.end()),
               z0 = *std::min_element(c.z.begin(), c.z.end());
  const auto cell = [cube](double v, double v0) { return static_cast<std::int64_t>(std::floor((v - v0) / cube)); };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);  // (cube key, point)
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t a = cell(c.x[i], x0), b = cell(c.y[i], y0), k = cell(c.z[i], z0);
    // A cloud wider than 2^21 cubes (21 km at a 2 cm gap) would wrap the key: then nothing is dropped.
    if (a >= kAxisCells - 2 || b >= kAxisCells - 2 || k >= kAxisCells - 2) return c;
    keyed[i] = {static_cast<std::uint64_t>(a) << (2 * kAxisBits) | static_cast<std::uint64_t>(b) << kAxisBits |
                    static_cast<std::uint64_t>(k),
                static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  // Cubes: runs of equal keys, begin[q] .. begin[q + 1], found by key through a hash index.
  std::vector<std::uint32_t> begin;
  for (std::uint32_t p = 0; p < n; ++p)
    if (p == 0 || keyed[p].first != keyed[p - 1].first) begin.push_back(p);
  const std::size_t cubes = begin.size();
  begin.push_back(static_cast<std::uint32_t>(n));
  std::vector<std::uint64_t> index_keys(kernels::hash_index_capacity_for(cubes), kernels::kNoMortonCode);
  std::vector<std::uint32_t> index_slots(index_keys.size());
  for (std::uint32_t q = 0; q < cubes; ++q) kernels::hash_index_insert(index_keys, index_slots, keyed[begin[q]].first, q);

  const double gap2 = gap * gap;
  const auto near = [&](std::uint32_t qa, std::uint32_t qb) {  // any pair within gap
    for (std::uint32_t p = begin[qa]; p < begin[qa + 1]; ++p) {
      const std::uint32_t a = keyed[p].second;
      for (std::uint32_t r = begin[qb]; r < begin[qb + 1]; ++r) {
        const std::uint32_t b = keyed[r].second;
        const double ex = c.x[a] - c.x[b], ey = c.y[a] - c.y[b], ez = c.z[a] - c.z[b];
        if (ex * ex + ey * ey + ez * ez <= gap2) return true;
      }
    }
    return false;
  };
  std::vector<std::uint32_t> parent(cubes);
  std::iota(parent.begin(), parent.end(), 0u);
  constexpr std::uint64_t kMask = kAxisCells - 1;
  for (std::uint32_t q = 0; q < cubes; ++q) {
    const std::uint64_t key = keyed[begin[q]].first;
    const auto a = static_cast<std::int64_t>(key >> (2 * kAxisBits)), b = static_cast<std::int64_t>((key >> kAxisBits) & kMask),
               k = static_cast<std::int64_t>(key & kMask);
    // Points within gap lie at most two cubes apart per axis; each pair of cubes is visited once, from
    // the one with the smaller key.
    for (std::int64_t da = -2; da <= 2; ++da)
      for (std::int64_t db = -2; db <= 2; ++db)
        for (std::int64_t dk = -2; dk <= 2; ++dk) {
          const std::int64_t na = a + da, nb = b + db, nk = k + dk;
          if (na < 0 || nb < 0 || nk < 0) continue;
          const std::uint64_t other_key =
              static_cast<std::uint64_t>(na) << (2 * kAxisBits) | static_cast<std::uint64_t>(nb) << kAxisBits | static_cast<std::uint64_t>(nk);
          if (other_key <= key) continue;
          const std::uint32_t other = kernels::hash_index_find(index_keys, index_slots, other_key);
          if (other == kernels::kNoSlot) continue;
          const std::uint32_t ra = find(parent, q), rb = find(parent, other);
          if (ra != rb && near(q, other)) parent[std::max(ra, rb)] = std::min(ra, rb);
        }
  }
  // Points per component and its lowest point index; the largest wins, ties to the lowest index.
  std::vector<std::uint32_t> root_of_point(n);
  std::vector<std::size_t> size(cubes, 0);
  std::vector<std::uint32_t> lowest(cubes, static_cast<std::uint32_t>(n));
  for (std::uint32_t q = 0; q < cubes; ++q) {
    const std::uint32_t r = find(parent, q);
    for (std::uint32_t p = begin[q]; p < begin[q + 1]; ++p) {
      root_of_point[keyed[p].second] = r;
      ++size[r];
      lowest[r] = std::min(lowest[r], keyed[p].second);
    }
  }
  std::uint32_t best = 0;
  for (std::uint32_t r = 1; r < cubes; ++r)
    if (size[r] > size[best] || (size[r] == size[best] && lowest[r] < lowest[best])) best = r;
  PointCloudSoA out;
  for (std::size_t i = 0; i < n; ++i)
    if (root_of_point[i] == best) out.x.push_back(c.x[i]), out.y.push_back(c.y[i]), out.z.push_back(c.z[i]);
  return out;
}

}  // namespace contactfuse
