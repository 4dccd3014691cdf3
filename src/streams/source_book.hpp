// Which generator sources are live, for a stream of sensor frames: a source is declared before its
// first cloud (so the frame rule, §4.3, waits for every cloud of the frame that brings it), and
// detached once it has delivered nothing for longer than detach_after_s (so frames stop waiting for a
// sensor that went quiet; its entries have expired by then when this is the integrator's timeout).
// One home for the rule: `generate` writes these as records, `run` and Pipeline apply them to an
// Integrator, and `generate | fuse` therefore does what `run` does.
#pragma once

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "contactfuse/core/types.hpp"

namespace contactfuse {

class SourceBook {
 public:
  explicit SourceBook(double detach_after_s) : detach_after_s_(detach_after_s) {}

  /// The live sources that deliver no cloud at t_s and have been silent for longer than
  /// detach_after_s, in the order they were declared. forget() each once its detach is applied.
  [[nodiscard]] std::vector<std::string> silent(const std::vector<HypothesisCloud>& clouds, double t_s) const {
    std::vector<std::string> out;
    for (const std::string& source : declared_) {
      const bool delivers =
          std::any_of(clouds.begin(), clouds.end(), [&](const HypothesisCloud& c) { return c.source == source; });
      const auto last = last_delivery_.find(source);
      const double since = last == last_delivery_.end() ? 0.0 : last->second;
      if (!delivers && t_s - since > detach_after_s_) out.push_back(source);
    }
    return out;
  }
  void forget(const std::string& source) { declared_.erase(std::find(declared_.begin(), declared_.end(), source)); }

  /// Records the clouds' deliveries; returns the sources among them not live yet, in cloud order.
  /// declare() them once their declaration is applied.
  [[nodiscard]] std::vector<std::string> deliver(const std::vector<HypothesisCloud>& clouds) {
    for (const HypothesisCloud& cloud : clouds) last_delivery_[cloud.source] = cloud.t_s;
    std::vector<std::string> fresh;
    for (const HypothesisCloud& cloud : clouds)
      if (std::find(declared_.begin(), declared_.end(), cloud.source) == declared_.end() &&
          std::find(fresh.begin(), fresh.end(), cloud.source) == fresh.end())
        fresh.push_back(cloud.source);
    return fresh;
  }
  void declare(const std::vector<std::string>& sources) {
    declared_.insert(declared_.end(), sources.begin(), sources.end());
  }

 private:
  double detach_after_s_;
  std::vector<std::string> declared_;  // live: declared, not detached since
  std::map<std::string, double> last_delivery_;  // source → t of its newest cloud
};

}  // namespace contactfuse
