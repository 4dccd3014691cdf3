// contactfuse — seeded noise for the simulated sensors (issue 9, design §3): one independent stream per
// sensor and touch, the same numbers with any compiler and standard library.
//
//   NoiseStream ft(run_seed, stream_key("box", 3, "force_torque"));
//   double n = ft.gaussian(0.05);          N(0, 0.05²)
//   bool spike = ft.bernoulli(2e-4);       one fault draw
//
// A stream is splitmix64 (Steele, Lea & Flood 2014) started from a hash of (run seed, key): the key
// names what the stream is for, so changing one sensor model never reshuffles another's noise.
// Gaussians come from Box–Muller on two uniforms, not std::normal_distribution, whose algorithm each
// standard library chooses for itself (libstdc++ and libc++ give different numbers for one seed).
// Thread-safety: a stream is a value; use one per thread.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace contactfuse {

/// "object/touch/sensor", the key convention of the experiment's streams (e.g. "box/3/tactile").
[[nodiscard]] std::string stream_key(std::string_view object, int touch, std::string_view sensor);

/// p · noise_scale clamped into [0, 1]: how `--noise S` scales a fault probability.
[[nodiscard]] double scaled_probability(double p, double noise_scale);

class NoiseStream {
 public:
  /// The stream of `key` in run `run_seed`; any two different (seed, key) pairs give unrelated streams.
  NoiseStream(std::uint64_t run_seed, std::string_view key);

  [[nodiscard]] std::uint64_t next_u64();  ///< the raw splitmix64 output
  [[nodiscard]] double uniform();  ///< in [0, 1), 53 random bits
  [[nodiscard]] double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  [[nodiscard]] double gaussian();  ///< N(0, 1), Box–Muller (the pair's second value is kept for the next call)
  [[nodiscard]] double gaussian(double sigma) { return sigma * gaussian(); }
  [[nodiscard]] bool bernoulli(double p) { return uniform() < p; }  ///< true with probability p (p ≤ 0: never)

  friend bool operator==(const NoiseStream&, const NoiseStream&) = default;

 private:
  std::uint64_t state_ = 0;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace contactfuse
