// Distance of points to a hand-sized sphere model (seed Appendix B): the kernel (squared-gap pruning,
// one root per sphere that can still win) against the plain loop over every sphere, on the same points.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <random>

#include "geometry/spheres.hpp"

namespace contactfuse::bench {
namespace {

struct Inputs {
  std::vector<double> cx, cy, cz, r, x, y, z, d;
  explicit Inputs(std::size_t points) {
    // Palm and three fingers, 58 spheres, as a three-finger hand model has.
    for (int i = 0; i < 16; ++i)
      cx.push_back(0.02 * (i % 4)), cy.push_back(0.02 * (i / 4)), cz.push_back(0.0), r.push_back(0.025);
    for (int f = 0; f < 3; ++f)
      for (int k = 0; k < 14; ++k)
        cx.push_back(0.03 * f), cy.push_back(0.08 + 0.008 * k), cz.push_back(0.01 * f), r.push_back(0.009);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-0.05, 0.25);
    for (std::size_t i = 0; i < points; ++i) x.push_back(u(rng)), y.push_back(u(rng)), z.push_back(u(rng) * 0.3);
    d.resize(points);
  }
};

void BM_SphereDistance_Kernel(benchmark::State& state) {
  Inputs in(static_cast<std::size_t>(state.range(0)));
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  for (auto _ : state) {
    arena.execute([&] { kernels::signed_distance_to_spheres({in.cx, in.cy, in.cz, in.r}, {in.x, in.y, in.z}, in.d); });
    benchmark::DoNotOptimize(in.d.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));  // points
}
BENCHMARK(BM_SphereDistance_Kernel)
    ->Args({100000, 1})
    ->Args({100000, 2})
    ->ArgNames({"points", "threads"})
    ->Unit(benchmark::kMicrosecond);

void BM_SphereDistance_NaiveLoop(benchmark::State& state) {
  Inputs in(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    for (std::size_t i = 0; i < in.x.size(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < in.r.size(); ++j)
        best = std::min(
            best, std::sqrt((in.x[i] - in.cx[j]) * (in.x[i] - in.cx[j]) + (in.y[i] - in.cy[j]) * (in.y[i] - in.cy[j]) +
                            (in.z[i] - in.cz[j]) * (in.z[i] - in.cz[j])) -
                      in.r[j]);
      in.d[i] = best;
    }
    benchmark::DoNotOptimize(in.d.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_SphereDistance_NaiveLoop)->Arg(100000)->ArgName("points")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace contactfuse::bench
