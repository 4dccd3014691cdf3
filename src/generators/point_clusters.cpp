#include "generators/point_clusters.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "grid/hash_index.hpp"

namespace contactfuse {
namespace {

constexpr int kAxisBits = 21;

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
  const auto cell = [cube](double v, double v0) {
    const double q = std::floor((v - v0) / cube);  // ≥ 0
    // Beyond 2^62 cubes (10^12 m at a 1 µm gap) every point shares one far cube.
    return q < 0x1p62 ? static_cast<std::int64_t>(q) : std::int64_t{1} << 62;
  };
  // Points sorted by cube; the hash key wraps each axis to 21 bits, so distinct cubes more than 2^21
  // apart can share a key: they stay distinct runs (sorted by their exact indices), and a lookup walks
  // the runs of its key.
  struct Keyed {
    std::uint64_t key;
    std::array<std::int64_t, 3> cube;
    std::uint32_t point;
    bool operator<(const Keyed& o) const {
      return key != o.key ? key < o.key : cube != o.cube ? cube < o.cube : point < o.point;
    }
  };
  const auto key_of = [](const std::array<std::int64_t, 3>& q) {
    constexpr std::uint64_t kMask = (std::uint64_t{1} << kAxisBits) - 1;
    return (static_cast<std::uint64_t>(q[0]) & kMask) << (2 * kAxisBits) |
           (static_cast<std::uint64_t>(q[1]) & kMask) << kAxisBits | (static_cast<std::uint64_t>(q[2]) & kMask);
  };
  std::vector<Keyed> keyed(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::array<std::int64_t, 3> q{cell(c.x[i], x0), cell(c.y[i], y0), cell(c.z[i], z0)};
    keyed[i] = {key_of(q), q, static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  // Cubes: runs of equal cube indices, begin[q] .. begin[q + 1]; the index maps a key to its first run.
  std::vector<std::uint32_t> begin;
  for (std::uint32_t p = 0; p < n; ++p)
    if (p == 0 || keyed[p].cube != keyed[p - 1].cube) begin.push_back(p);
  const std::size_t cubes = begin.size();
  begin.push_back(static_cast<std::uint32_t>(n));
  std::vector<std::uint64_t> index_keys(kernels::hash_index_capacity_for(cubes), kernels::kNoMortonCode);
  std::vector<std::uint32_t> index_slots(index_keys.size());
  for (std::uint32_t q = 0; q < cubes; ++q)
    if (q == 0 || keyed[begin[q]].key != keyed[begin[q - 1]].key)
      kernels::hash_index_insert(index_keys, index_slots, keyed[begin[q]].key, q);
  const auto find_cube = [&](const std::array<std::int64_t, 3>& q) -> std::uint32_t {
    const std::uint64_t key = key_of(q);
    std::uint32_t r = kernels::hash_index_find(index_keys, index_slots, key);
    if (r == kernels::kNoSlot) return r;
    for (; r < cubes && keyed[begin[r]].key == key; ++r)
      if (keyed[begin[r]].cube == q) return r;
    return kernels::kNoSlot;
  };

  const double gap2 = gap * gap;
  const auto near = [&](std::uint32_t qa, std::uint32_t qb) {  // any pair within gap
    for (std::uint32_t p = begin[qa]; p < begin[qa + 1]; ++p) {
      const std::uint32_t a = keyed[p].point;
      for (std::uint32_t r = begin[qb]; r < begin[qb + 1]; ++r) {
        const std::uint32_t b = keyed[r].point;
        const double ex = c.x[a] - c.x[b], ey = c.y[a] - c.y[b], ez = c.z[a] - c.z[b];
        if (ex * ex + ey * ey + ez * ez <= gap2) return true;
      }
    }
    return false;
  };
  std::vector<std::uint32_t> parent(cubes);
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::uint32_t q = 0; q < cubes; ++q) {
    const std::array<std::int64_t, 3> here = keyed[begin[q]].cube;
    // Points within gap lie at most two cubes apart per axis; each pair of cubes is visited once, from
    // the one with the smaller indices.
    for (std::int64_t da = -2; da <= 2; ++da)
      for (std::int64_t db = -2; db <= 2; ++db)
        for (std::int64_t dk = -2; dk <= 2; ++dk) {
          const std::array<std::int64_t, 3> there{here[0] + da, here[1] + db, here[2] + dk};
          if (there[0] < 0 || there[1] < 0 || there[2] < 0 || !(here < there)) continue;
          const std::uint32_t other = find_cube(there);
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
      root_of_point[keyed[p].point] = r;
      ++size[r];
      lowest[r] = std::min(lowest[r], keyed[p].point);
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

double median_point_spacing(const PointCloudSoA& c, std::size_t samples) {
  const std::size_t n = c.size();
  if (n < 2 || samples == 0) return std::numeric_limits<double>::infinity();
  const std::size_t count = std::min(samples, n), stride = n / count;
  std::vector<double> nearest;
  nearest.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = k * stride;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double dx = c.x[j] - c.x[i], dy = c.y[j] - c.y[i], dz = c.z[j] - c.z[i];
      best = std::min(best, dx * dx + dy * dy + dz * dz);
    }
    nearest.push_back(std::sqrt(best));
  }
  std::nth_element(nearest.begin(), nearest.begin() + static_cast<std::ptrdiff_t>(count / 2), nearest.end());
  return nearest[count / 2];
}

ClusterGap cluster_gap_for(const PointCloudSoA& cloud, double gap_m, PointCloudSoA& largest) {
  ClusterGap out;
  out.gap_m = gap_m;
  largest = largest_cluster(cloud, gap_m);
  // Only a cloud the configured gap shatters pays for the spacing (the dense views of a depth camera
  // keep most of their points in one piece and never get here).
  if (gap_m <= 0 || cloud.size() < 3 || 2 * largest.size() >= cloud.size()) return out;
  out.spacing_m = median_point_spacing(cloud);
  if (!(std::isfinite(out.spacing_m) && out.spacing_m > gap_m / 2)) return out;  // several pieces, each dense
  out.gap_m = 2.5 * out.spacing_m;
  out.widened = true;
  largest = largest_cluster(cloud, out.gap_m);
  return out;
}

}  // namespace contactfuse
