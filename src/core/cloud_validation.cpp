#include "core/cloud_validation.hpp"

#include <atomic>
#include <cmath>
#include <string>

#include "contactfuse/core/hypothesis_space.hpp"
#include "blocking.hpp"
#include "grid/hash_index.hpp"  // kNoSlot
#include "util/text_format.hpp"

namespace contactfuse {
namespace {

constexpr kernels::Blocking kBlocking = kernels::kCloudValidationBlocking;

bool finite3(double a, double b, double c) { return std::isfinite(a) && std::isfinite(b) && std::isfinite(c); }

bool force_ok(double f) { return std::abs(f) <= HypothesisSpace::kMaxAbsForceN; }  // false for NaN

bool point_ok(const HypothesisCloudView& c, std::size_t i) {
  const double p = c.likelihood[i];
  return finite3(c.x_m[i], c.y_m[i], c.z_m[i]) && p >= 0.0 && p <= 1.0 &&
         (!c.has_force() || (force_ok(c.fx_n[i]) && force_ok(c.fy_n[i]) && force_ok(c.fz_n[i])));
}

std::string point_problem(const HypothesisCloudView& c, std::size_t i) {
  const std::string where = "point " + std::to_string(i) + ": ";
  if (!finite3(c.x_m[i], c.y_m[i], c.z_m[i])) return where + "coordinate is NaN or infinite";
  const double p = c.likelihood[i];
  if (!std::isfinite(p)) return where + "likelihood is NaN or infinite";
  if (!(p >= 0.0 && p <= 1.0)) return where + "likelihood " + format_number(p) + " is outside [0, 1]";
  return where + "force is NaN, infinite or beyond ±" + format_number(HypothesisSpace::kMaxAbsForceN) + " N";
}

/// Rejects what the kernels assume never happens; the first bad point (smallest index) is named.
}  // namespace

void validate_cloud(const HypothesisCloudView& c) {
  if (c.source.empty()) throw InputError("cloud has an empty source id");
  if (!std::isfinite(c.t_s)) throw InputError("cloud time is NaN or infinite");
  if (static_cast<unsigned>(c.type) > static_cast<unsigned>(HypothesisType::kNull))
    throw InputError("cloud type " + std::to_string(static_cast<unsigned>(c.type)) +
                     " is not regular, support or null");
  const std::size_t n = c.x_m.size();
  if (c.y_m.size() != n || c.z_m.size() != n)
    throw InputError("x, y and z have different lengths (" + std::to_string(n) + ", " + std::to_string(c.y_m.size()) +
                     ", " + std::to_string(c.z_m.size()) + ")");
  if (c.likelihood.size() != n)
    throw InputError(std::to_string(n) + " points but " + std::to_string(c.likelihood.size()) + " likelihoods");
  if (c.has_force() && (c.fx_n.size() != n || c.fy_n.size() != n || c.fz_n.size() != n))
    throw InputError(std::to_string(n) + " points but " + std::to_string(c.fx_n.size()) + " force vectors");
  if (!c.has_force() && (!c.fy_n.empty() || !c.fz_n.empty())) throw InputError("force has an empty x component");
  if (n >= kernels::kNoSlot) throw InputError("cloud has " + std::to_string(n) + " points; the limit is 2^32 - 2");
  std::atomic<std::size_t> first_bad{n};
  kernels::for_blocks(kBlocking, n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (point_ok(c, i)) continue;
      std::size_t seen = first_bad.load(std::memory_order_relaxed);
      while (i < seen && !first_bad.compare_exchange_weak(seen, i, std::memory_order_relaxed)) {
      }
      break;  // later points of this block cannot beat i
    }
  });
  if (first_bad.load() < n) throw InputError(point_problem(c, first_bad.load()));
}

}  // namespace contactfuse
