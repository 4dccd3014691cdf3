// Fusion throughput (hypotheses/s): contactfuse's HypothesisSpace against the seed's OctoMap OcTree
// indexing a std::list (§4.6.3), on the same clouds.
//
//   Insert  an empty space takes one cloud (every voxel new); contactfuse reuses one cleared space, the
//           seed builds a new tree and list (its design allocates a node per voxel either way)
//   Update  a space that already holds the cloud's voxels takes a new cloud from another source over
//           the same voxels (the steady state of a running integrator: look up, fuse, replace)
// The same two cases with a library hash map per point (bench/baselines/hash_map_fusion_baseline.hpp):
// a reserved absl::flat_hash_map and a reserved std::unordered_map in place of the Morton hash grid.
// contactfuse runs in an arena of Arg(1) threads.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include "bench_inputs.hpp"
#include "contactfuse/core/hypothesis_space.hpp"
#include <unordered_map>

#include <absl/container/flat_hash_map.h>

#include "baselines/hash_map_fusion_baseline.hpp"
#include "baselines/seed_octree_baseline.hpp"

namespace contactfuse::bench {
namespace {

void BM_FusionInsert_Contactfuse(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const HypothesisCloud cloud = random_cloud(n, "a", 1);
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  HypothesisSpace space(kVoxelM);
  for (auto _ : state) {
    space.clear();  // keeps its buffers, as a batch reprocessor reusing one space does
    arena.execute([&] { space.add_cloud(cloud); });
    benchmark::DoNotOptimize(space.voxel_count());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}

void BM_FusionInsert_SeedOctree(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const HypothesisCloud cloud = random_cloud(n, "a", 1);
  for (auto _ : state) {
    SeedOctreeIntegrator seed(kVoxelM);
    seed.add_cloud(cloud.x_m.data(), cloud.y_m.data(), cloud.z_m.data(), cloud.likelihood.data(), n, 0, 0.0);
    benchmark::DoNotOptimize(seed.size());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}

void BM_FusionUpdate_Contactfuse(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  HypothesisCloud first = random_cloud(n, "a", 1), second = first;
  second.source = "b";
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  HypothesisSpace space(kVoxelM);
  arena.execute([&] { space.add_cloud(first); });
  for (auto _ : state) {
    second.t_s += 0.001;
    arena.execute([&] { space.add_cloud(second); });
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["voxels"] = static_cast<double>(space.voxel_count());
}

void BM_FusionUpdate_SeedOctree(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const HypothesisCloud cloud = random_cloud(n, "a", 1);
  SeedOctreeIntegrator seed(kVoxelM);
  seed.add_cloud(cloud.x_m.data(), cloud.y_m.data(), cloud.z_m.data(), cloud.likelihood.data(), n, 0, 0.0);
  double t = 0.0;
  for (auto _ : state) {
    t += 0.001;
    seed.add_cloud(cloud.x_m.data(), cloud.y_m.data(), cloud.z_m.data(), cloud.likelihood.data(), n, 1, t);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["voxels"] = static_cast<double>(seed.size());
}

template <class Map>
void BM_FusionInsert_Map(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const HypothesisCloud cloud = random_cloud(n, "a", 1);
  for (auto _ : state) {
    MapFusion<Map> fusion(kVoxelM, n);
    fusion.add_cloud(cloud.x_m.data(), cloud.y_m.data(), cloud.z_m.data(), cloud.likelihood.data(), n, 0, 0.0);
    benchmark::DoNotOptimize(fusion.size());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}

template <class Map>
void BM_FusionUpdate_Map(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const HypothesisCloud cloud = random_cloud(n, "a", 1);
  MapFusion<Map> fusion(kVoxelM, n);
  fusion.add_cloud(cloud.x_m.data(), cloud.y_m.data(), cloud.z_m.data(), cloud.likelihood.data(), n, 0, 0.0);
  double t = 0.0;
  for (auto _ : state) {
    t += 0.001;
    fusion.add_cloud(cloud.x_m.data(), cloud.y_m.data(), cloud.z_m.data(), cloud.likelihood.data(), n, 1, t);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["voxels"] = static_cast<double>(fusion.size());
}

using AbslMap = absl::flat_hash_map<std::uint64_t, std::uint32_t>;
using StdMap = std::unordered_map<std::uint64_t, std::uint32_t>;
void BM_FusionInsert_AbslMap(benchmark::State& state) { BM_FusionInsert_Map<AbslMap>(state); }
void BM_FusionInsert_StdMap(benchmark::State& state) { BM_FusionInsert_Map<StdMap>(state); }
void BM_FusionUpdate_AbslMap(benchmark::State& state) { BM_FusionUpdate_Map<AbslMap>(state); }
void BM_FusionUpdate_StdMap(benchmark::State& state) { BM_FusionUpdate_Map<StdMap>(state); }

void sizes_and_threads(benchmark::internal::Benchmark* b) {
  for (const std::int64_t n : {1'000, 10'000, 100'000, 1'000'000})
    for (const std::int64_t threads : {1, 2}) b->Args({n, threads});
  b->ArgNames({"hypotheses", "threads"})->Unit(benchmark::kMicrosecond);
}

void sizes(benchmark::internal::Benchmark* b) {
  for (const std::int64_t n : {1'000, 10'000, 100'000, 1'000'000}) b->Args({n});
  b->ArgNames({"hypotheses"})->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_FusionInsert_Contactfuse)->Apply(sizes_and_threads);
BENCHMARK(BM_FusionInsert_SeedOctree)->Apply(sizes);
BENCHMARK(BM_FusionUpdate_Contactfuse)->Apply(sizes_and_threads);
BENCHMARK(BM_FusionUpdate_SeedOctree)->Apply(sizes);
BENCHMARK(BM_FusionInsert_AbslMap)->Apply(sizes);
BENCHMARK(BM_FusionInsert_StdMap)->Apply(sizes);
BENCHMARK(BM_FusionUpdate_AbslMap)->Apply(sizes);
BENCHMARK(BM_FusionUpdate_StdMap)->Apply(sizes);

}  // namespace
}  // namespace contactfuse::bench
