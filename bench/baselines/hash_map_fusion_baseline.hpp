// Baselines for the fusion kernel: the same per-point fusion as the seed's Alg. 4.1 (merge a cloud's
// points per voxel, overwrite the source's entry), with a library hash map from voxel code to a dense
// slot in place of contactfuse's Morton hash grid and its sort-then-scan: a reserved
// absl::flat_hash_map and a reserved std::unordered_map, per point, serially. The columns are the same
// structure of arrays (likelihood and time per source, indexed by slot).
//
//   MapFusion<absl::flat_hash_map<std::uint64_t, std::uint32_t>> fusion(voxel_m, reserve_voxels);
//   fusion.add_cloud(x, y, z, p, n, source, t);
//
// Header-only and used only by bench/ (absl stays out of the library). Not thread-safe.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "grid/morton.hpp"

namespace contactfuse::bench {

template <class Map>
class MapFusion {
 public:
  static constexpr int kSources = 2;

  MapFusion(double voxel_m, std::size_t reserve_voxels) : voxel_m_(voxel_m) {
    index_.reserve(reserve_voxels);  // reserved, as a fair baseline must be
    for (auto& c : columns_)
      c.likelihood.reserve(reserve_voxels), c.t.reserve(reserve_voxels), c.cloud.reserve(reserve_voxels);
  }

  void add_cloud(const double* x, const double* y, const double* z, const double* p, std::size_t n, int source,
                 double t) {
    Column& col = columns_[static_cast<std::size_t>(source)];
    ++cloud_;
    for (std::size_t i = 0; i < n; ++i) {
      std::uint64_t code;
      if (!kernels::voxel_code_of(Eigen::Vector3d(x[i], y[i], z[i]), voxel_m_, code)) continue;
      const auto [it, inserted] = index_.try_emplace(code, static_cast<std::uint32_t>(slots_));
      if (inserted) {
        ++slots_;
        for (auto& c : columns_) c.likelihood.push_back(0.0), c.t.push_back(0.0), c.cloud.push_back(0);
      }
      const std::uint32_t slot = it->second;
      // Rule 2: points of one cloud in one voxel merge (min(1, sum)); rule 3: the entry is replaced.
      col.likelihood[slot] = col.cloud[slot] == cloud_ ? std::min(1.0, col.likelihood[slot] + p[i]) : p[i];
      col.cloud[slot] = cloud_;
      col.t[slot] = t;
    }
  }

  [[nodiscard]] std::size_t size() const { return slots_; }

 private:
  struct Column {
    std::vector<double> likelihood, t;
    std::vector<std::uint32_t> cloud;  // the cloud that last wrote the entry
  };
  double voxel_m_;
  Map index_;
  std::array<Column, kSources> columns_;
  std::size_t slots_ = 0;
  std::uint32_t cloud_ = 0;
};

}  // namespace contactfuse::bench
