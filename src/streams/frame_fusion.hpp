// One sensor frame through the generators into an Integrator, in two phases so that a caller can
// write each frame as soon as it exists: prepare() runs the generators and applies the frame's source
// changes (SourceBook: detach the silent, declare the new), fuse() fuses one of its clouds. `run`
// (streams/generate_stream.cpp) and Pipeline are both this, so they give the same frames.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "contactfuse/core/integrator.hpp"
#include "contactfuse/generators/generator_set.hpp"
#include "streams/source_book.hpp"

namespace contactfuse {

class FrameFusion {
 public:
  /// Both are held by reference and must outlive this.
  FrameFusion(GeneratorSet& generators, Integrator& integrator, double detach_after_s)
      : generators_(generators), integrator_(integrator), book_(detach_after_s) {}

  /// The frame's clouds, failures and warnings; the sources silent for too long are detached and the
  /// new ones declared. Throws what declare_sources throws (the clouds are then not to be fused).
  [[nodiscard]] GeneratedClouds prepare(const SensorFrame& frame) {
    GeneratedClouds generated = generators_.generate(frame);
    apply_source_changes(generated.clouds, frame.t_s);
    return generated;
  }

  /// prepare()'s second half, for a caller that reports the generators' messages in between.
  void apply_source_changes(const std::vector<HypothesisCloud>& clouds, double t_s) {
    for (const std::string& source : book_.silent(clouds, t_s)) {
      integrator_.detach(source, t_s);
      book_.forget(source);
    }
    const std::vector<std::string> fresh = book_.deliver(clouds);
    if (!fresh.empty()) {
      integrator_.declare_sources(fresh);
      book_.declare(fresh);  // only once accepted
    }
  }

  /// Fuses one of prepare()'s clouds: the frame it completed, if any. Throws what add_cloud throws
  /// (InputError, FrameError, bad_alloc); the next cloud may still be fused.
  [[nodiscard]] std::optional<Frame> fuse(const HypothesisCloud& cloud) { return integrator_.add_cloud(cloud); }

  [[nodiscard]] const Integrator& integrator() const { return integrator_; }

 private:
  GeneratorSet& generators_;
  Integrator& integrator_;
  SourceBook book_;
};

}  // namespace contactfuse
