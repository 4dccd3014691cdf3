// A steady stream allocates nothing per cloud: every buffer that fusion needs (voxel keys, the sort's
// scratch, the slot reduction, the expiry queues, the columns, the grid) is reused from cloud to cloud
// once the stream has warmed up. Its own binary, because it replaces the global operator new to count
// the calls.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include "contactfuse/core/hypothesis_space.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::size_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace contactfuse {
namespace {

constexpr double kVoxelM = 0.005;

/// n points at random in a cube of side box_m at the origin.
HypothesisCloud box_cloud(const std::string& source, std::size_t n, double box_m, double t, std::mt19937_64& rng,
                          bool force) {
  std::uniform_real_distribution<double> pos(0.0, box_m), p(0.05, 0.4);
  HypothesisCloud c;
  c.source = source;
  c.t_s = t;
  c.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (force) {
      c.push_back(pos(rng), pos(rng), pos(rng), p(rng), 0.0, 0.0, -1.0);
    } else {
      c.push_back(pos(rng), pos(rng), pos(rng), p(rng));
    }
  }
  return c;
}

/// One point at the centre of every voxel of the cube: after it, no cloud in the cube adds a slot.
HypothesisCloud lattice(const std::string& source, double box_m) {
  HypothesisCloud c;
  c.source = source;
  const int side = static_cast<int>(std::lround(box_m / kVoxelM));
  for (int x = 0; x < side; ++x)
    for (int y = 0; y < side; ++y)
      for (int z = 0; z < side; ++z) c.push_back((x + 0.5) * kVoxelM, (y + 0.5) * kVoxelM, (z + 0.5) * kVoxelM, 0.1);
  return c;
}

std::size_t allocations_of(const std::function<void()>& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}

struct Case {
  std::size_t points;
  double box_m;
  int warm_clouds, measured_clouds;
};

TEST(SteadyState, FusingCloudsAllocatesNothingOnceWarm) {
  // Stream-sized clouds (the serial paths) over 64 voxels, and 200k-point clouds (the partitioned sort
  // and slot reduction) over 27k voxels; two sources, one with forces, expiring after 0.05 s. Each
  // source keeps its voxels live, so no slot empties and nothing is compacted, and the warm-up lets
  // the expiry queues reach their steady size (they grow geometrically, then trim in place).
  for (const Case& k : {Case{40, 0.02, 600, 300}, Case{200000, 0.15, 12, 12}}) {
    std::mt19937_64 rng(k.points);
    HypothesisSpace space(kVoxelM);
    space.add_cloud(lattice("ft", k.box_m));
    space.add_cloud(lattice("tactile", k.box_m));
    std::vector<HypothesisCloud> clouds;  // made before counting: building a cloud allocates
    const int total = k.warm_clouds + k.measured_clouds;
    for (int c = 0; c < total; ++c)
      clouds.push_back(box_cloud(c % 2 ? "tactile" : "ft", k.points, k.box_m, 0.01 * (c + 1), rng, c % 2 == 0));
    const auto add = [&](int c) {
      space.add_cloud(clouds[static_cast<std::size_t>(c)], HypothesisSpace::Expiry{0.01 * (c + 1), 0.05});
    };
    for (int c = 0; c < k.warm_clouds; ++c) add(c);
    const std::size_t slots = space.slot_count();
    const std::size_t allocations = allocations_of([&] {
      for (int c = k.warm_clouds; c < total; ++c) add(c);
    });
    EXPECT_EQ(allocations, 0u) << k.points << "-point clouds";
    EXPECT_EQ(space.slot_count(), slots) << "the grid grew: the case does not test the steady state";
    EXPECT_GT(space.entry_count(), space.voxel_count()) << "both sources are live";
  }
}

}  // namespace
}  // namespace contactfuse
