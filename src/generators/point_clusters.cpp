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

/// The cloud's points sorted by cube of gap / 2 (their diagonal is 0.87 gap, so the points of one
/// cube are connected): cube q holds keyed[begin[q] .. begin[q + 1]). The hash key wraps each axis to
/// 21 bits, so distinct cubes more than 2^21 apart can share a key: they stay distinct runs (sorted by
/// their exact indices), and a lookup walks the runs of its key.
class CubeGrid {
 public:
  struct Keyed {
    std::uint64_t key;
    std::array<std::int64_t, 3> cube;
    std::uint32_t point;
    bool operator<(const Keyed& o) const {
      return key != o.key ? key < o.key : cube != o.cube ? cube < o.cube : point < o.point;
    }
  };

  CubeGrid(const PointCloudSoA& c, double gap) {
    const std::size_t n = c.size();
    const double cube = gap / 2;
    const double x0 = *std::min_element(c.x.begin(), c.x.end()), y0 = *std::min_element(c.y.begin(), c.y.end()),
                 z0 = *std::min_element(c.z.begin(), c.z.end());
    const auto cell = [cube](double v, double v0) {
      const double q = std::floor((v - v0) / cube);  // ≥ 0
      // Beyond 2^62 cubes (10^12 m at a 1 µm gap) every point shares one far cube.
      return q < 0x1p62 ? static_cast<std::int64_t>(q) : std::int64_t{1} << 62;
    };
    keyed_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::array<std::int64_t, 3> q{cell(c.x[i], x0), cell(c.y[i], y0), cell(c.z[i], z0)};
      keyed_[i] = {key_of(q), q, static_cast<std::uint32_t>(i)};
    }
    std::sort(keyed_.begin(), keyed_.end());
    for (std::uint32_t p = 0; p < n; ++p)
      if (p == 0 || keyed_[p].cube != keyed_[p - 1].cube) begin_.push_back(p);
    cubes_ = begin_.size();
    begin_.push_back(static_cast<std::uint32_t>(n));
    index_keys_.assign(kernels::hash_index_capacity_for(cubes_), kernels::kNoMortonCode);
    index_slots_.resize(index_keys_.size());
    for (std::uint32_t q = 0; q < cubes_; ++q)  // the index maps a key to its first run
      if (q == 0 || keyed_[begin_[q]].key != keyed_[begin_[q - 1]].key)
        kernels::hash_index_insert(index_keys_, index_slots_, keyed_[begin_[q]].key, q);
  }

  [[nodiscard]] std::size_t cubes() const { return cubes_; }
  [[nodiscard]] const std::array<std::int64_t, 3>& cube_of(std::uint32_t q) const { return keyed_[begin_[q]].cube; }
  /// The points of cube q: keyed()[begin(q) .. begin(q + 1)).
  [[nodiscard]] std::uint32_t begin(std::uint32_t q) const { return begin_[q]; }
  [[nodiscard]] const std::vector<Keyed>& keyed() const { return keyed_; }

  /// The cube of these indices, or kNoSlot.
  [[nodiscard]] std::uint32_t find_cube(const std::array<std::int64_t, 3>& q) const {
    const std::uint64_t key = key_of(q);
    std::uint32_t r = kernels::hash_index_find(index_keys_, index_slots_, key);
    if (r == kernels::kNoSlot) return r;
    for (; r < cubes_ && keyed_[begin_[r]].key == key; ++r)
      if (keyed_[begin_[r]].cube == q) return r;
    return kernels::kNoSlot;
  }

  /// Whether any point of cube qa lies within √gap2 of one of cube qb.
  [[nodiscard]] bool near(const PointCloudSoA& c, double gap2, std::uint32_t qa, std::uint32_t qb) const {
    for (std::uint32_t p = begin_[qa]; p < begin_[qa + 1]; ++p) {
      const std::uint32_t a = keyed_[p].point;
      for (std::uint32_t r = begin_[qb]; r < begin_[qb + 1]; ++r) {
        const std::uint32_t b = keyed_[r].point;
        const double ex = c.x[a] - c.x[b], ey = c.y[a] - c.y[b], ez = c.z[a] - c.z[b];
        if (ex * ex + ey * ey + ez * ez <= gap2) return true;
      }
    }
    return false;
  }

 private:
  static std::uint64_t key_of(const std::array<std::int64_t, 3>& q) {
    constexpr std::uint64_t kMask = (std::uint64_t{1} << kAxisBits) - 1;
    return (static_cast<std::uint64_t>(q[0]) & kMask) << (2 * kAxisBits) |
           (static_cast<std::uint64_t>(q[1]) & kMask) << kAxisBits | (static_cast<std::uint64_t>(q[2]) & kMask);
  }

  std::vector<Keyed> keyed_;
  std::vector<std::uint32_t> begin_;
  std::size_t cubes_ = 0;
  std::vector<std::uint64_t> index_keys_;
  std::vector<std::uint32_t> index_slots_;
};

/// Union-find over the cubes: two cubes are joined when a point of one lies within gap of one of the
/// other. Points within gap lie at most two cubes apart per axis; each pair of cubes is visited once,
/// from the one with the smaller indices.
std::vector<std::uint32_t> join_near_cubes(const CubeGrid& grid, const PointCloudSoA& c, double gap) {
  const double gap2 = gap * gap;
  std::vector<std::uint32_t> parent(grid.cubes());
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::uint32_t q = 0; q < grid.cubes(); ++q) {
    const std::array<std::int64_t, 3> here = grid.cube_of(q);
    for (std::int64_t da = -2; da <= 2; ++da)
      for (std::int64_t db = -2; db <= 2; ++db)
        for (std::int64_t dk = -2; dk <= 2; ++dk) {
          const std::array<std::int64_t, 3> there{here[0] + da, here[1] + db, here[2] + dk};
          if (there[0] < 0 || there[1] < 0 || there[2] < 0 || !(here < there)) continue;
          const std::uint32_t other = grid.find_cube(there);
          if (other == kernels::kNoSlot) continue;
          const std::uint32_t ra = find(parent, q), rb = find(parent, other);
          if (ra != rb && grid.near(c, gap2, q, other)) parent[std::max(ra, rb)] = std::min(ra, rb);
        }
  }
  return parent;
}

}  // namespace

PointCloudSoA largest_cluster(const PointCloudSoA& c, double gap) {
  const std::size_t n = c.size();
  if (gap <= 0 || n < 2) return c;
  const CubeGrid grid(c, gap);
  std::vector<std::uint32_t> parent = join_near_cubes(grid, c, gap);
  // Points per component and its lowest point index; the largest wins, ties to the lowest index.
  const std::size_t cubes = grid.cubes();
  std::vector<std::uint32_t> root_of_point(n);
  std::vector<std::size_t> size(cubes, 0);
  std::vector<std::uint32_t> lowest(cubes, static_cast<std::uint32_t>(n));
  for (std::uint32_t q = 0; q < cubes; ++q) {
    const std::uint32_t r = find(parent, q);
    for (std::uint32_t p = grid.begin(q); p < grid.begin(q + 1); ++p) {
      const std::uint32_t point = grid.keyed()[p].point;
      root_of_point[point] = r;
      ++size[r];
      lowest[r] = std::min(lowest[r], point);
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
