// kernels/parallel — the one way the stages split a loop across the caller's TBB arena.
//
//   for_blocks({cutoff, grain}, n, body)   body(begin, end) over [0, n): inline below the cutoff,
//                                           else tbb::parallel_for with that grain
//
// Each stage picks its own cutoff and grain (explicit, as small_gicp does): below the cutoff, waking a
// worker costs more than the loop. Bodies must write disjoint data or reduce in an order-independent
// way; every stage that uses this is checked 1 thread against 2 in the tests.
#pragma once

#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace contactfuse::kernels {

struct Blocking {
  std::size_t serial_cutoff;  ///< below this many elements the loop runs inline
  std::size_t grain;          ///< elements per task above it
};

template <class Body>
void for_blocks(Blocking blocking, std::size_t n, Body&& body) {
  if (n < blocking.serial_cutoff) {
    body(std::size_t{0}, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, blocking.grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

}  // namespace contactfuse::kernels
