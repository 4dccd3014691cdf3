// Helpers shared by the tests: small clouds and running code inside an arena of N threads.
#pragma once

#include <initializer_list>
#include <string>

#include <tbb/task_arena.h>

#include "contactfuse/core/types.hpp"

namespace contactfuse::test {

struct P {
  double x, y, z, p;
};

inline HypothesisCloud cloud(const std::string& source, double t, std::initializer_list<P> points,
                             HypothesisType type = HypothesisType::kRegular) {
  HypothesisCloud c;
  c.source = source;
  c.t_s = t;
  c.type = type;
  for (const P& q : points) c.push_back(q.x, q.y, q.z, q.p);
  return c;
}

/// Whether the test program runs under a sanitizer (scripts/sanitized.sh, scripts/tsan.sh). The
/// experiment-heavy tests take a smaller case there, with the same assertions, so that CI's sanitized
/// share can run them: the planner's inverse kinematics is several times slower under ASan.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif
/// `full` in a plain build, `sanitized` under a sanitizer.
constexpr int sized(int full, int sanitized) { return kSanitized ? sanitized : full; }

template <class F>
auto in_arena(int threads, F&& f) {
  tbb::task_arena arena(threads);
  return arena.execute(std::forward<F>(f));
}

}  // namespace contactfuse::test
