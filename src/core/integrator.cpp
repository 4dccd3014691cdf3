#include "contactfuse/core/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>

#include <tbb/task_arena.h>

#include "util/text_format.hpp"

namespace contactfuse {

void IntegratorConfig::validate() const {
  if (!valid_voxel_size(voxel_size_m))
    throw InputError("voxel size must lie in [" + format_number(kMinVoxelSizeM) + ", " + format_number(kMaxVoxelSizeM) +
                     "] m, got " + format_number(voxel_size_m));
  if (!(std::isfinite(timeout_s) && timeout_s >= 0.0))
    throw InputError("timeout must be a finite number >= 0 s, got " + format_number(timeout_s));
  if (threads < 0 || threads > 1024) throw InputError("threads must lie in [0, 1024], got " + std::to_string(threads));
  condensation.validate();
  tracking.validate();
  limits.validate();
}

struct Integrator::Impl {
  explicit Impl(const IntegratorConfig& c)
      : config(c), arena(c.threads == 0 ? tbb::task_arena::automatic : c.threads), space(c.voxel_size_m, c.limits),
        tracker(c.tracking) {
    activation_order.reserve(HypothesisSpace::kMaxSources);  // so that activate() never allocates
    space.set_candidate_threshold(c.condensation.effective_threshold());  // the frames' candidates, marked
  }

  IntegratorConfig config;
  tbb::task_arena arena;
  HypothesisSpace space;
  ContactTracker tracker;
  CondensationWorkspace workspace;
  double now_s = -std::numeric_limits<double>::infinity();
  std::uint64_t active = 0;  // bit s: source s is active
  std::uint64_t delivered = 0;  // bit s: source s sent a cloud since the last frame
  std::vector<int> activation_order;

  void check_time(double t_s) const {
    if (!std::isfinite(t_s)) throw InputError("time is NaN or infinite");
    if (t_s < now_s)
      throw InputError("time goes backwards: t = " + format_number(t_s) + " s is before the newest time read, " +
                       format_number(now_s) + " s");
  }

  void activate(int s) {
    const std::uint64_t bit = std::uint64_t{1} << s;
    if ((active & bit) == 0) activation_order.push_back(s);
    active |= bit;
  }

  Frame frame() {
    Frame out;
    out.t_s = now_s;
    arena.execute([&] {
      space.expire(now_s, config.timeout_s);  // rule 5, at the newest time read
      out.contacts = condense(space, config.condensation, workspace);
      out.contacts_dropped = workspace.contacts_dropped();
    });
    if (config.tracking.enabled) tracker.update(out);
    return out;
  }
};

Integrator::Integrator(const IntegratorConfig& config) {
  config.validate();
  impl_ = std::make_unique<Impl>(config);
}
Integrator::~Integrator() = default;
Integrator::Integrator(Integrator&&) noexcept = default;
Integrator& Integrator::operator=(Integrator&&) noexcept = default;

void Integrator::declare_sources(const std::vector<std::string>& sources) {
  impl_->space.register_sources(sources);  // all or nothing
  for (const std::string& name : sources) impl_->activate(impl_->space.find_source(name));
}

std::optional<Frame> Integrator::add_cloud(const HypothesisCloudView& cloud) {
  Impl& m = *impl_;
  m.check_time(cloud.t_s);
  // Rule 5: expiry at the cloud's time comes first, so an expired null no longer discards and a silent
  // declared source cannot keep the others' expired entries alive. Throws before changing anything.
  m.arena.execute([&] { m.space.add_cloud(cloud, HypothesisSpace::Expiry{cloud.t_s, m.config.timeout_s}); });
  m.now_s = cloud.t_s;
  const int s = m.space.find_source(cloud.source);
  m.activate(s);
  m.delivered |= std::uint64_t{1} << s;
  if ((m.delivered & m.active) != m.active) return std::nullopt;  // rule 9: wait for every active source
  Frame frame;
  try {
    frame = m.frame();
  } catch (const std::bad_alloc&) {
    // The cloud is in and the space consistent (expiry and compaction allocate before they move
    // anything); the deliveries stay, so the next cloud tries the frame again.
    throw FrameError("cloud fused, but its frame could not be condensed: out of memory");
  }
  m.delivered = 0;
  return frame;
}

void Integrator::detach(const std::string& source, double t_s) {
  Impl& m = *impl_;
  const int s = m.space.find_source(source);
  if (s < 0 || (m.active & (std::uint64_t{1} << s)) == 0)
    throw InputError("cannot detach source " + json_quoted(source) + ": it is not active");
  m.check_time(t_s);
  m.arena.execute([&] { m.space.remove_source_entries(source); });  // rule 6: unplugged means gone
  m.now_s = t_s;
  m.active &= ~(std::uint64_t{1} << s);
  m.delivered &= ~(std::uint64_t{1} << s);
  std::erase(m.activation_order, s);
}

Frame Integrator::take_frame() { return impl_->frame(); }

double Integrator::now_s() const { return impl_->now_s; }

std::vector<std::string> Integrator::active_sources() const {
  std::vector<std::string> out;
  for (const int s : impl_->activation_order) out.push_back(impl_->space.source_names()[static_cast<std::size_t>(s)]);
  return out;
}

const HypothesisSpace& Integrator::space() const { return impl_->space; }
const IntegratorConfig& Integrator::config() const { return impl_->config; }

}  // namespace contactfuse
