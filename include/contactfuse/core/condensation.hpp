// contactfuse — contact condensation (seed §4.6.2): fused voxels in, contacts out.
//
//   CondensationMethod  cluster (threshold, union-find clusters, centroid per cluster), centroid, threshold
//   CondensationConfig  method and threshold τ, with the seed's defaults
//   condense(space, config[, workspace])   one Frame's contacts from the space's live candidates
//   CondensationWorkspace                   buffers to reuse between calls at frame rate
//
// Thread-safety: condense() only reads the space; run it while nothing writes to that space. A
// workspace serves one call at a time.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "contactfuse/core/types.hpp"

namespace contactfuse {

class HypothesisSpace;

enum class CondensationMethod {
  kCluster,  ///< H ≥ τ, 26-connected components (union-find), one contact each (merge_radius_m); τ = 0.1
  kCentroid,  ///< H ≥ τ, one contact from all candidates; τ = 0.1
  kThreshold,  ///< H ≥ τ, one contact per voxel; τ = 0.6
};

[[nodiscard]] const char* to_string(CondensationMethod method);
[[nodiscard]] bool parse_condensation_method(const std::string& text, CondensationMethod& out);
/// A voxel passes τ when H ≥ τ − kThresholdTolerance: fused likelihoods carry rounding (one entry of
/// p = 0.1 fuses to 1 − (1 − 0.1) = 0.0999…), and a likelihood of exactly τ must pass.
inline constexpr double kThresholdTolerance = 1e-12;

/// The seed's threshold for each method: 0.1 for cluster and centroid, 0.6 for threshold (§4.6.2).
[[nodiscard]] double default_threshold(CondensationMethod method);

struct CondensationConfig {
  CondensationMethod method = CondensationMethod::kCluster;  ///< the seed's experiments use cluster (§4.7.1)
  std::optional<double> threshold;  ///< τ in (0, 1]; unset = default_threshold(method)
  /// cluster only: clusters whose centroids lie within this distance [m] of each other (single
  /// linkage) are one contact (not in the seed; 0 = the seed's 26-connected components alone). A
  /// single contact's hypotheses above τ often come in pieces a voxel or two apart (a force-torque
  /// line crossing a voxel row, a range patch split by the robot's surface band), which the seed's
  /// rule reports as several contacts a centimetre apart. ≥ 0; the run config's default is measured
  /// on the touch experiment (docs/experiment.md).
  double merge_radius_m = 0.0;
  /// The most contacts a frame reports, ≥ 1: the most massive, the rest left out and counted
  /// (CondensationWorkspace::contacts_dropped, Frame::contacts_dropped), so that a space of isolated
  /// voxels (a contact each) cannot make a frame of millions. 1024: the touch experiment's frames
  /// have at most a handful (4 in seed 2's logs); the threshold method makes one a voxel above τ.
  std::size_t max_contacts = kDefaultMaxContacts;
  static constexpr std::size_t kDefaultMaxContacts = 1024;
  double effective_threshold() const { return threshold ? *threshold : default_threshold(method); }

  /// Throws InputError naming the first bad field: a method that is none of the three, a threshold
  /// set outside (0, 1], a negative merge radius or max_contacts 0.
  void validate() const;
  friend bool operator==(const CondensationConfig&, const CondensationConfig&) = default;
};

/// Buffers for condense(), kept between calls so that a stream of frames does not allocate and
/// page-fault its scratch memory anew each time.
class CondensationWorkspace {
 public:
  CondensationWorkspace();
  ~CondensationWorkspace();
  CondensationWorkspace(CondensationWorkspace&&) noexcept;
  CondensationWorkspace& operator=(CondensationWorkspace&&) noexcept;
  /// Contacts the last condense() with this workspace left out past max_contacts.
  [[nodiscard]] std::size_t contacts_dropped() const;

 private:
  friend std::vector<Contact> condense(const HypothesisSpace&, const CondensationConfig&, CondensationWorkspace&);
  struct Buffers;
  std::unique_ptr<Buffers> buffers_;
};

/// Condenses the space's contact candidates at its current time into contacts sorted by descending
/// mass (ties: by the smallest voxel Morton code, so the order is total and thread-independent).
/// Throws InputError for a bad config (CondensationConfig::validate). Parallel stages run in the
/// caller's TBB arena.
[[nodiscard]] std::vector<Contact> condense(const HypothesisSpace& space, const CondensationConfig& config,
                                            CondensationWorkspace& workspace);
/// The same with a temporary workspace.
[[nodiscard]] std::vector<Contact> condense(const HypothesisSpace& space, const CondensationConfig& config);

}  // namespace contactfuse
