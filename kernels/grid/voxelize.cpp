#include "grid/voxelize.hpp"

#include <algorithm>
#include <atomic>

#if defined(__SSE2__) && defined(__x86_64__)
#include <emmintrin.h>
#endif

#include "grid/morton.hpp"
#include "blocking.hpp"
#include "grid/hash_index.hpp"
#include "grid/radix_sort.hpp"

namespace contactfuse::kernels {
namespace {

constexpr Blocking kBlocking = kVoxelizeBlocking;

/// Point i's key by the scalar rule; false when a coordinate is off the grid.
inline bool scalar_key(const CloudSpans& points, double v, std::size_t i, CodeIndex& key) {
  std::int32_t kx, ky, kz;
  if (!voxel_index_of(points.x[i], v, kx) || !voxel_index_of(points.y[i], v, ky) || !voxel_index_of(points.z[i], v, kz))
    return false;
  key = {encode_morton(kx, ky, kz), static_cast<std::uint32_t>(i)};
  return true;
}

#if defined(__SSE2__) && defined(__x86_64__)
/// voxel_index_of on two coordinates at once, biased by 2^20 and spread for the Morton code
/// (spread_bits_3d's steps on 64-bit lanes). `ok` gets two all-ones lanes where the index is in range.
inline __m128i spread_axis(__m128d p, __m128d v, __m128d& ok) {
  const __m128d lo = _mm_set1_pd(static_cast<double>(kVoxelIndexMin));
  const __m128d hi = _mm_set1_pd(static_cast<double>(kVoxelIndexMax) + 1.0);
  const __m128d q = _mm_div_pd(p, v);  // the exact quotient of the scalar rule
  ok = _mm_and_pd(ok, _mm_and_pd(_mm_cmpge_pd(q, lo), _mm_cmplt_pd(q, hi)));  // false for NaN
  // Clamped so that the conversion is defined for every lane (min returns its second operand for NaN).
  const __m128d qc = _mm_max_pd(_mm_min_pd(q, _mm_set1_pd(static_cast<double>(kVoxelIndexMax))), lo);
  const __m128i t = _mm_cvttpd_epi32(qc);  // truncation toward zero, two int32 in the low half
  const __m128i above =
      _mm_shuffle_epi32(_mm_castpd_si128(_mm_cmpgt_pd(_mm_cvtepi32_pd(t), qc)), _MM_SHUFFLE(3, 3, 2, 0));
  const __m128i k =
      _mm_add_epi32(_mm_add_epi32(t, above), _mm_set1_epi32(static_cast<int>(kMortonBias)));  // floor, biased
  __m128i x = _mm_unpacklo_epi32(k, _mm_setzero_si128());  // two uint64 lanes
  // The steps of spread_bits_3d (kernels/morton), spelled out: the shift counts must be immediates.
  x = _mm_and_si128(_mm_or_si128(x, _mm_slli_epi64(x, 32)), _mm_set1_epi64x(0x001f00000000ffffLL));
  x = _mm_and_si128(_mm_or_si128(x, _mm_slli_epi64(x, 16)), _mm_set1_epi64x(0x001f0000ff0000ffLL));
  x = _mm_and_si128(_mm_or_si128(x, _mm_slli_epi64(x, 8)), _mm_set1_epi64x(0x100f00f00f00f00fLL));
  x = _mm_and_si128(_mm_or_si128(x, _mm_slli_epi64(x, 4)), _mm_set1_epi64x(0x10c30c30c30c30c3LL));
  x = _mm_and_si128(_mm_or_si128(x, _mm_slli_epi64(x, 2)), _mm_set1_epi64x(0x1249249249249249LL));
  return x;
}
#endif

}  // namespace

std::size_t voxel_keys(const CloudSpans& points, double voxel_size_m, std::vector<CodeIndex>& keys) {
  const std::size_t n = points.x.size();
  keys.resize(n);
  // Rule 1: k = floor(p / v) per axis, exactly voxel_index_of. The smallest bad index wins, whatever
  // the schedule.
  std::atomic<std::size_t> first_bad{kAllInRange};
  const auto mark_bad = [&](std::size_t i) {
    std::size_t seen = first_bad.load(std::memory_order_relaxed);
    while (i < seen && !first_bad.compare_exchange_weak(seen, i, std::memory_order_relaxed)) {
    }
    keys[i] = {kNoMortonCode, static_cast<std::uint32_t>(i)};
  };
  for_blocks(kBlocking, n, [&](std::size_t begin, std::size_t end) {
    std::size_t i = begin;
#if defined(__SSE2__) && defined(__x86_64__)
    // Two points a step on baseline x86-64: the scalar loop's three divisions and conversions were
    // 18 ns a point, most of a steady-state update (docs/benchmarks.md).
    const __m128d v = _mm_set1_pd(voxel_size_m);
    for (; i + 2 <= end; i += 2) {
      __m128d ok = _mm_castsi128_pd(_mm_set1_epi32(-1));
      const __m128i cx = spread_axis(_mm_loadu_pd(&points.x[i]), v, ok);
      const __m128i cy = spread_axis(_mm_loadu_pd(&points.y[i]), v, ok);
      const __m128i cz = spread_axis(_mm_loadu_pd(&points.z[i]), v, ok);
      if (_mm_movemask_pd(ok) != 3) {  // a point off the grid: the scalar rule reports it
        for (std::size_t j = i; j < i + 2; ++j)
          if (!scalar_key(points, voxel_size_m, j, keys[j])) mark_bad(j);
        continue;
      }
      const __m128i code = _mm_or_si128(cx, _mm_or_si128(_mm_slli_epi64(cy, 1), _mm_slli_epi64(cz, 2)));
      keys[i] = {static_cast<std::uint64_t>(_mm_cvtsi128_si64(code)), static_cast<std::uint32_t>(i)};
      keys[i + 1] = {static_cast<std::uint64_t>(_mm_cvtsi128_si64(_mm_unpackhi_epi64(code, code))),
                     static_cast<std::uint32_t>(i + 1)};
    }
#endif
    for (; i < end; ++i)
      if (!scalar_key(points, voxel_size_m, i, keys[i])) mark_bad(i);
  });
  return first_bad.load();
}

void group_voxels(std::vector<CodeIndex>& keys, const CloudSpans& points, VoxelizedCloud& out,
                  VoxelizeScratch& scratch) {
  const std::size_t n = keys.size();
  const bool with_force = !points.fx.empty();

  // Stage 2: stable by code, so equal codes stay in index order, whatever the thread count.
  radix_sort_by_code(keys, scratch.sort_buffer, scratch.sort_counts);

  // Stage 3: runs of equal codes. Finding the run starts is one sequential pass over the keys;
  // reducing each run gathers its points in index order.
  auto& run_begin = scratch.run_begin;
  run_begin.resize(n + 1);
  std::size_t runs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    run_begin[runs] = static_cast<std::uint32_t>(i);
    runs += (i + 1 == n || keys[i + 1].code != keys[i].code) ? 1 : 0;  // branch-free run ends
  }
  // run_begin[r] now holds the last index of run r; turn that into [begin, end) bounds.
  for (std::size_t r = runs; r-- > 0;) run_begin[r + 1] = run_begin[r] + 1;
  run_begin[0] = 0;

  out.codes.resize(runs);
  out.likelihood.resize(runs);
  out.fx.resize(with_force ? runs : 0);
  out.fy.resize(with_force ? runs : 0);
  out.fz.resize(with_force ? runs : 0);
  for_blocks(kBlocking, runs, [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r) {
      VoxelSums sums;
      for (std::uint32_t k = run_begin[r]; k < run_begin[r + 1]; ++k) {
        const std::uint32_t i = keys[k].index;
        detail::add_point(sums, points.likelihood[i], points, i, with_force);
      }
      out.codes[r] = keys[run_begin[r]].code;
      detail::finish_voxel(sums, with_force, out, r);
    }
  });
}

std::size_t voxelize_cloud(const CloudSpans& points, double voxel_size_m, VoxelizedCloud& out,
                           VoxelizeScratch& scratch) {
  if (const std::size_t bad = voxel_keys(points, voxel_size_m, scratch.keys); bad != kAllInRange) return bad;
  group_voxels(scratch.keys, points, out, scratch);
  return kAllInRange;
}

}  // namespace contactfuse::kernels
