// contactfuse — the contact hypotheses integrator (seed §4.6): clouds in, frames of contacts out.
//
//   IntegratorConfig config;                  voxel size, timeout, condensation, threads (defaults below)
//   Integrator integrator(config);
//   integrator.declare_sources({"tactile", "force_torque"});   optional: who must report before a frame
//   if (auto frame = integrator.add_cloud(cloud)) use(*frame);  a frame once every active source reported
//   integrator.detach("tactile", t);          unplug a source: its entries go at once
//   integrator.take_frame();                  condense now, whatever has been delivered
//
// Frame rule (§4.6.1, "the integrator waits until the hypotheses of all the active sources are
// received"): after each cloud, when every active source has delivered at least one cloud since the
// last frame, a frame is emitted at that cloud's time. A source becomes active with its first cloud
// or by declare_sources(). Time is log time: the newest timestamp read is "now", and it never goes back.
//
// Errors: add_cloud() and detach() throw InputError for bad input and then have changed no state.
// Thread-safety: one thread at a time per Integrator. Its parallel stages run in a private TBB arena of
// `threads` threads; the results are bit-for-bit the same for any thread count.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "contactfuse/core/condensation.hpp"
#include "contactfuse/core/contact_tracker.hpp"
#include "contactfuse/core/hypothesis_space.hpp"
#include "contactfuse/core/types.hpp"

namespace contactfuse {

struct IntegratorConfig {
  double voxel_size_m = kDefaultVoxelSizeM;  ///< voxel edge [m], in [kMinVoxelSizeM, kMaxVoxelSizeM] (seed §4.7: 5 mm)
  /// Entries older than now − timeout are dropped [s], ≥ 0. The seed leaves it to the generators'
  /// update rate (§4.6.1); 1 s is the first implementation's value, not yet tuned.
  double timeout_s = 1.0;
  CondensationConfig condensation;  ///< method and threshold τ
  int threads = 0;  ///< parallelism of the stages, in [0, 1024]; 0 = all cores
  TrackingConfig tracking;  ///< enabled: frames carry contact ids and events
  HypothesisSpace::Limits limits;  ///< points a cloud and voxels held; a cloud past one is refused

  /// Throws InputError naming the first bad field. The constructor of Integrator calls it.
  void validate() const;
  friend bool operator==(const IntegratorConfig&, const IntegratorConfig&) = default;
};

class Integrator {
 public:
  explicit Integrator(const IntegratorConfig& config = {});
  ~Integrator();
  Integrator(Integrator&&) noexcept;
  Integrator& operator=(Integrator&&) noexcept;

  /// Makes these sources active (the header record of a log). Throws InputError for an empty name or
  /// more than HypothesisSpace::kMaxSources sources.
  void declare_sources(const std::vector<std::string>& sources);

  /// Fuses one cloud (rules 2–7) and, when the frame rule is met, expires old entries (rule 5) and
  /// returns the condensed frame at cloud.t_s. Throws InputError (state unchanged) for a bad cloud or a
  /// time before now_s(), std::bad_alloc (state unchanged) when the cloud does not fit in memory, and
  /// FrameError when the cloud was fused but memory ran out building the frame.
  [[nodiscard]] std::optional<Frame> add_cloud(const HypothesisCloudView& cloud);

  /// Unplugs an active source at time t_s: the frame rule stops waiting for it, and its entries are
  /// removed (rule 6). Throws InputError when
  /// the source is not active or t_s is before now_s().
  void detach(const std::string& source, double t_s);

  /// Expires and condenses now, whether or not the frame rule is met; does not reset deliveries.
  [[nodiscard]] Frame take_frame();

  [[nodiscard]] double now_s() const;  ///< newest time read; −∞ before the first record
  [[nodiscard]] std::vector<std::string> active_sources() const;  ///< in activation order
  [[nodiscard]] const HypothesisSpace& space() const;
  [[nodiscard]] const IntegratorConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace contactfuse
