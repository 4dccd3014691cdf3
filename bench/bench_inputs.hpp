// Deterministic benchmark inputs shared by the fusion and condensation benchmarks.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <unordered_set>

#include "contactfuse/core/types.hpp"
#include "grid/morton.hpp"

namespace contactfuse::bench {

inline constexpr double kVoxelM = 0.005;

/// n hypotheses of `source` around (cx, 0.1, 0.3), normally spread by spread_m, each of likelihood p:
/// one generator's cloud around a contact (the stream benchmarks and the soak).
inline HypothesisCloud gaussian_blob(const std::string& source, HypothesisType type, std::size_t n, double spread_m,
                                     double p, std::mt19937_64& rng, double cx) {
  std::normal_distribution<double> d(0.0, spread_m);
  HypothesisCloud c;
  c.source = source;
  c.type = type;
  c.reserve(n);
  for (std::size_t i = 0; i < n; ++i) c.push_back(cx + d(rng), 0.1 + d(rng), 0.3 + d(rng), p);
  return c;
}

/// One frame of the four-source stream around a contact at x = cx: tactile 64 points, force-torque
/// 400, support 200, null 100 (BM_Stream_Integrator and the soak).
inline std::array<HypothesisCloud, 4> four_source_frame(std::mt19937_64& rng, double cx) {
  return {gaussian_blob("tactile", HypothesisType::kRegular, 64, 0.004, 0.6, rng, cx),
          gaussian_blob("force_torque", HypothesisType::kRegular, 400, 0.02, 1.0 / 400, rng, cx),
          gaussian_blob("simulator", HypothesisType::kSupport, 200, 0.006, 0.5, rng, cx),
          gaussian_blob("free_space", HypothesisType::kNull, 100, 0.01, 1.0, rng, cx + 0.05)};
}

/// n hypotheses spread so that they fill about n / 2 voxels of a cube (two per voxel on average, as a
/// dense generator cloud does), likelihood in (0, 0.5].
inline HypothesisCloud random_cloud(std::size_t n, const std::string& source, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double side_m = kVoxelM * std::cbrt(static_cast<double>(n) / 2.0);
  std::uniform_real_distribution<double> pos(0.0, side_m), p(0.001, 0.5);
  HypothesisCloud c;
  c.source = source;
  c.reserve(n);
  for (std::size_t i = 0; i < n; ++i) c.push_back(0.3 + pos(rng), -0.2 + pos(rng), 0.5 + pos(rng), p(rng));
  return c;
}

/// n distinct voxel centres drawn at random from a cube at fill fraction `fill`: at 0.3 the occupied
/// voxels percolate into large, tangled components — the cluttered space the seed warns about.
inline HypothesisCloud cluttered_voxels(std::size_t n, double fill, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto side = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(n) / fill)));
  std::uniform_int_distribution<int> k(0, side - 1);
  std::unordered_set<std::uint64_t> seen;
  seen.reserve(2 * n);
  HypothesisCloud c;
  c.source = "clutter";
  c.reserve(n);
  std::uniform_real_distribution<double> p(0.2, 1.0);
  while (c.size() < n) {
    const int x = k(rng), y = k(rng), z = k(rng);
    if (!seen.insert(kernels::encode_morton(x, y, z)).second) continue;
    c.push_back((x + 0.5) * kVoxelM, (y + 0.5) * kVoxelM, (z + 0.5) * kVoxelM, p(rng));
  }
  return c;
}

}  // namespace contactfuse::bench
