// Baseline: the seed thesis' contact-hypothesis integrator (§4.6.3), rebuilt
// on OctoMap so benchmarks can compare contactfuse against it. A std::list of
// hypotheses is indexed by an octree whose leaves hold iterators into the list.
// OctoMap stays behind a pimpl so including this header needs only the stdlib.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

namespace contactfuse::bench {

class SeedOctreeIntegrator {
 public:
  // OctoMap's tree depth is fixed at 16, so the usable cube is
  // [-32768, 32768) * voxel_size_m per axis.
  explicit SeedOctreeIntegrator(double voxel_size_m);
  ~SeedOctreeIntegrator();
  SeedOctreeIntegrator(const SeedOctreeIntegrator&) = delete;
  SeedOctreeIntegrator& operator=(const SeedOctreeIntegrator&) = delete;

  // Alg. 4.1. Points coordToKeyChecked rejects (outside the tree, or not
  // finite) are skipped and added to rejected().
  void add_cloud(const double* x, const double* y, const double* z, const double* likelihood, std::size_t n, int source,
                 double t_s);

  // Eq. 4.14 (noisy-OR over per-source entries); out vectors are cleared first.
  // Output follows list order, i.e. order of first insertion.
  std::size_t fused_above(double threshold, std::vector<double>& cx, std::vector<double>& cy, std::vector<double>& cz,
                          std::vector<double>& h) const;

  // Drops entries with now_s - t > timeout_s; empty hypotheses leave both the
  // list and the tree.
  void expire(double now_s, double timeout_s);

  std::size_t size() const;  // hypotheses in the list
  std::size_t rejected() const;  // points skipped by add_cloud, cumulative

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace contactfuse::bench
