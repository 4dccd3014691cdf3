// kernels/parallel — the one way the kernels split a loop across the caller's TBB arena.
//
//   for_blocks({cutoff, grain}, n, body)   body(begin, end) over [0, n): inline below the cutoff,
//                                           else parallel_range with that grain
//   parallel_range(n, grain, body)          body(begin, end) over pieces of [0, n), in parallel
//   max_concurrency()                       threads the calling arena may use
//
// Each stage picks its own cutoff and grain (explicit, as small_gicp does): below the cutoff, waking a
// worker costs more than the loop. Bodies must write disjoint data or reduce in an order-independent
// way, and be correct for any split of the range; every stage that uses this is checked 1 thread
// against 2 in the tests.
//
// Backends: TBB (tbb::parallel_for, in the caller's arena). With CONTACTFUSE_STD_THREAD_BACKEND the
// pieces run on std::threads instead (kStdThreads of them, started per loop): ThreadSanitizer cannot
// see the synchronisation of Debian's uninstrumented TBB, but it sees std::thread's. Only the
// ThreadSanitizer build of the kernels and the core (scripts/tsan.sh) defines it.
#pragma once

#include <cstddef>

#if defined(CONTACTFUSE_STD_THREAD_BACKEND)
#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>
#else
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

namespace contactfuse::kernels {

struct Blocking {
  std::size_t serial_cutoff;  ///< below this many elements the loop runs inline
  std::size_t grain;  ///< elements per task above it
};

#if defined(CONTACTFUSE_STD_THREAD_BACKEND)
inline constexpr int kStdThreads = 4;  // more than the machine's 2 cores: more interleavings to check

inline int max_concurrency() { return kStdThreads; }

template <class Body>
void parallel_range(std::size_t n, std::size_t grain, Body&& body) {
  const std::size_t piece = std::max<std::size_t>(grain, 1);
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t begin = next.fetch_add(piece); begin < n; begin = next.fetch_add(piece))
      body(begin, std::min(n, begin + piece));
  };
  std::vector<std::thread> threads;
  for (int k = 1; k < kStdThreads; ++k) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
}
#else
inline int max_concurrency() { return tbb::this_task_arena::max_concurrency(); }

template <class Body>
void parallel_range(std::size_t n, std::size_t grain, Body&& body) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}
#endif

template <class Body>
void for_blocks(Blocking blocking, std::size_t n, Body&& body) {
  if (n < blocking.serial_cutoff) {
    body(std::size_t{0}, n);
    return;
  }
  parallel_range(n, blocking.grain, body);
}

}  // namespace contactfuse::kernels
