// Ray casting (rays/s) and closest-point queries (points/s) against a box on a table, as the range
// generator's OGM initialisation and the simulator generator use them.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <random>

#include "contactfuse/model/scene.hpp"

namespace contactfuse::bench {
namespace {

Scene box_scene() {
  Scene scene;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(Eigen::Vector3d(0.5, 0.0, 0.1));
  scene.add_mesh("box", TriangleMesh::box({0.1, 0.1, 0.2}), pose);
  scene.add_table_plane(0.0, 2.0);
  scene.commit();
  return scene;
}

void BM_RayCast_Embree(benchmark::State& state) {
  const Scene scene = box_scene();
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::vector<double> ox(n, 0.0), oy(n, 0.0), oz(n, 1.0), dx(n), dy(n), dz(n, -0.8);
  for (std::size_t i = 0; i < n; ++i) dx[i] = 0.5 + u(rng), dy[i] = u(rng);  // a camera looking at the box
  RayHits hits;
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  for (auto _ : state) {
    arena.execute([&] { scene.cast_rays({ox, oy, oz, dx, dy, dz}, hits); });
    benchmark::DoNotOptimize(hits.t.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));  // rays
}
BENCHMARK(BM_RayCast_Embree)
    ->Args({100000, 1})
    ->Args({100000, 2})
    ->ArgNames({"rays", "threads"})
    ->Unit(benchmark::kMicrosecond);

/// A depth camera's rays in pixel order (row-major, 400 × 250 over the same view): coherent packets.
void BM_RayCast_Embree_Image(benchmark::State& state) {
  const Scene scene = box_scene();
  constexpr std::size_t kCols = 400, kRows = 250, n = kCols * kRows;
  std::vector<double> ox(n, 0.0), oy(n, 0.0), oz(n, 1.0), dx(n), dy(n), dz(n, -0.8);
  for (std::size_t r = 0; r < kRows; ++r)
    for (std::size_t c = 0; c < kCols; ++c)
      dx[r * kCols + c] = 0.4 + 0.2 * static_cast<double>(c) / kCols,
                     dy[r * kCols + c] = -0.1 + 0.2 * static_cast<double>(r) / kRows;
  RayHits hits;
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    arena.execute([&] { scene.cast_rays({ox, oy, oz, dx, dy, dz}, hits); });
    benchmark::DoNotOptimize(hits.t.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));  // rays
}
BENCHMARK(BM_RayCast_Embree_Image)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMicrosecond);

void BM_ClosestPoint_Embree(benchmark::State& state) {
  const Scene scene = box_scene();
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::vector<double> x(n), y(n), z(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = 0.5 + u(rng), y[i] = u(rng), z[i] = 0.1 + u(rng);
  ClosestPoints out;
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  for (auto _ : state) {
    arena.execute([&] { scene.closest_points(x, y, z, 0.05, out); });
    benchmark::DoNotOptimize(out.distance.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));  // points
}
BENCHMARK(BM_ClosestPoint_Embree)
    ->Args({100000, 1})
    ->Args({100000, 2})
    ->ArgNames({"points", "threads"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace contactfuse::bench
