// kernels/voxelize — one cloud's points into unique voxels (fusion semantics rules 1–2).
//
//   voxelize_cloud(points, voxel_size_m, out, scratch) -> index of the first out-of-range point, or kAllInRange
//   voxel_keys(points, voxel_size_m, keys) -> the same      stage 1 alone: keys[i] = {code of point i, i}
//   group_voxels(keys, points, out, scratch)                stages 2–3 over any subset of those keys
//
// Stages (small_gicp style: sort then scan runs of equal keys, no concurrent hash inserts):
//   1. Morton code of every point, in parallel;
//   2. stable radix sort of (code, point index) pairs by code — equal codes stay in index order, so
//      the order, and the floating-point sums below, are the same for any thread count;
//   3. one output voxel per run of equal codes: likelihood min(1, Σ p) keeps a single-contact cloud's
//      total mass (Eq. 4.1); force is the likelihood-weighted mean (Alg. 4.1, weightedMean).
// Every voxel's sums run over its points in index order (detail::add_point), here and in
// kernels/grid/reduce_by_slot, so a voxel is bit for bit the same whichever kernel forms it.
// Pure functions over spans; `scratch` only saves allocations between calls. Run in the caller's arena.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "blocking.hpp"

namespace contactfuse::kernels {

struct CloudSpans {
  std::span<const double> x, y, z, likelihood;
  std::span<const double> fx, fy, fz;  ///< empty when the cloud carries no force
};

struct VoxelizedCloud {
  std::vector<std::uint64_t> codes;  ///< ascending, unique
  std::vector<double> likelihood;  ///< min(1, Σ p) per voxel
  std::vector<double> fx, fy, fz;  ///< empty when the cloud carries no force
  std::size_t size() const { return codes.size(); }
};

struct CodeIndex {
  std::uint64_t code;
  std::uint32_t index;
  friend bool operator<(const CodeIndex& a, const CodeIndex& b) {
    return a.code != b.code ? a.code < b.code : a.index < b.index;
  }
};

/// Rule 2's sums over one voxel's points, added in index order.
struct VoxelSums {
  double p = 0.0, wfx = 0.0, wfy = 0.0, wfz = 0.0, fx = 0.0, fy = 0.0, fz = 0.0;
  std::uint32_t count = 0;
};

struct VoxelizeScratch {
  std::vector<CodeIndex> keys;
  std::vector<CodeIndex> sort_buffer;
  std::vector<std::array<std::uint32_t, 256>> sort_counts;  // radix_sort_by_code's block counts
  std::vector<std::uint32_t> run_begin;
};

inline constexpr std::size_t kAllInRange = static_cast<std::size_t>(-1);
/// Below this many points every stage runs serially: TBB's task overhead would dominate.
inline constexpr std::size_t kVoxelizeSerialCutoff = kVoxelizeBlocking.serial_cutoff;

/// Precondition: x, y, z, likelihood (and fx, fy, fz when present) have one size, below 2^32, and all
/// values are finite. Returns kAllInRange on success; otherwise the smallest index of a point whose
/// voxel index is outside the 21-bit range, and `out` is unspecified.
std::size_t voxelize_cloud(const CloudSpans& points, double voxel_size_m, VoxelizedCloud& out,
                           VoxelizeScratch& scratch);

/// Stage 1 (rule 1): keys[i] = {Morton code of point i's voxel, i}. Same precondition and return
/// value as voxelize_cloud; keys is resized to the point count.
std::size_t voxel_keys(const CloudSpans& points, double voxel_size_m, std::vector<CodeIndex>& keys);

/// Stages 2–3: sorts `keys` (codes of the points they index, indices ascending) by code and writes one
/// voxel per distinct code. keys.size() < 2^32.
void group_voxels(std::vector<CodeIndex>& keys, const CloudSpans& points, VoxelizedCloud& out,
                  VoxelizeScratch& scratch);

namespace detail {

/// Rule 2 for one voxel: likelihood min(1, Σ p) (Eq. 4.1: the voxel keeps the mass of its points);
/// force the likelihood-weighted mean, or with no weight at all the plain mean.
/// p is points.likelihood[i], passed by callers that already hold it.
inline void add_point(VoxelSums& s, double p, const CloudSpans& points, std::size_t i, bool with_force) {
  s.p += p;
  ++s.count;
  if (with_force) {
    s.wfx += p * points.fx[i], s.wfy += p * points.fy[i], s.wfz += p * points.fz[i];
    s.fx += points.fx[i], s.fy += points.fy[i], s.fz += points.fz[i];
  }
}

template <class Out>
inline void finish_voxel(const VoxelSums& s, bool with_force, Out& out, std::size_t r) {
  out.likelihood[r] = std::min(1.0, s.p);
  if (with_force) {
    const double count = static_cast<double>(s.count);
    const bool weighted = s.p > 0.0;
    out.fx[r] = weighted ? s.wfx / s.p : s.fx / count;
    out.fy[r] = weighted ? s.wfy / s.p : s.fy / count;
    out.fz[r] = weighted ? s.wfz / s.p : s.fz / count;
  }
}

}  // namespace detail

}  // namespace contactfuse::kernels
