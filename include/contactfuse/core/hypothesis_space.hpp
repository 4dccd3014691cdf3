// contactfuse — the hypothesis space HS (seed §4.2.1, §4.6.1): a Morton-coded hash grid of voxels with
// per-voxel, per-source entries, in structure-of-arrays.
//
//   HypothesisSpace space(0.005);            voxel size [m]; valid range in voxel_grid.hpp (21 bits/axis)
//   HypothesisSpace space(0.005, {.max_voxels = 1 << 20});   bounded memory: see Limits
//   space.add_cloud(cloud, Expiry{t, T});    expire at t (rule 5), drop the source's entries if the cloud
//                                            replaces (rule 7), merge points per voxel (rule 2), overwrite
//                                            the source's entry in each voxel (rule 3), nulls discard (rule 4)
//   space.expire(now_s, timeout_s);          drop entries older than the timeout, and empty voxels
//   space.remove_source_entries("tactile");  a detached source's entries go at once
//
// Rule numbers are those of docs/formats.md (fusion semantics v2).
//   space.voxel_at(p) / voxels() / …         inspection: one voxel's entries, or every live voxel's H
//
// Layout: a dense array of voxel slots (their 63-bit Morton codes), an open-addressing index from code
// to slot, and one column per source (flags, likelihood, timestamp, optional force) indexed by slot.
// No octree, no linked list: fusing a voxel is a walk down one row of at most kMaxSources columns.
//
// Thread-safety: not thread-safe. Const members may run concurrently with each other; a non-const
// member needs exclusive access. Parallel stages run inside the caller's TBB arena.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "contactfuse/core/types.hpp"
#include "contactfuse/core/voxel_grid.hpp"

namespace contactfuse {

struct CondensationConfig;
class CondensationWorkspace;

/// Bounds on what one space holds, so that no input can take more memory than they allow. A cloud
/// that would pass one is refused whole (InputError naming the limit) and the space is unchanged.
/// Defaults: RELIABILITY.md, "Bounded memory and time", gives what they were chosen on.
struct HypothesisSpaceLimits {
  /// The largest max_voxels: slot numbers are 32-bit, and 2^32 − 1 marks "no slot".
  static constexpr std::size_t kMostVoxels = (std::size_t{1} << 32) - 2;
  /// Points in one cloud. add_cloud's scratch is about 150 bytes a point while the cloud is fused
  /// (measured: 1.45 GB for 1e7 points), so 2^24 bounds it near 2.4 GB.
  std::size_t max_cloud_points = std::size_t{1} << 24;
  /// Voxels held once the cloud is in, after its own expiry and replacement (a cloud back in an
  /// emptied voxel counts as new). A voxel of two sources costs
  /// about 150 bytes, 17 more a source (measured: 1e6 voxels, 150 MB); a frame's contacts are
  /// bounded apart, by CondensationConfig::max_contacts.
  /// At most 2^32 − 2.
  std::size_t max_voxels = std::size_t{1} << 22;
  /// A cloud of at most this many points leaves add_cloud's scratch in place for the next cloud, so
  /// that a steady stream allocates nothing; a larger one gives it back when it is done (fused or
  /// refused), so that one huge cloud does not hold its 150 bytes a point for the rest of the run.
  /// 2^21 (about 300 MB kept at most): above the largest cloud a 64 MiB record holds (about 2 M
  /// points in `.cfl`) and the densest first view measured (1.2 M). Any value; 0 keeps nothing.
  std::size_t kept_scratch_points = std::size_t{1} << 21;
  /// Throws InputError naming the first bad field (each ≥ 1, max_voxels ≤ 2^32 − 2).
  void validate() const;
  /// Throws InputError when a cloud of `points` points is over max_cloud_points. add_cloud calls it;
  /// a frontend that copies a cloud in (the Python module) calls it before the copy.
  void check_cloud_points(std::size_t points) const;
  friend bool operator==(const HypothesisSpaceLimits&, const HypothesisSpaceLimits&) = default;
};

class HypothesisSpace {
 public:
  /// Sources are bits of a 64-bit mask in the fusion loops.
  static constexpr int kMaxSources = 64;
  /// Largest accepted |force component| [N]: far beyond any robot, and small enough that sums over
  /// 2^32 hypotheses stay finite.
  static constexpr double kMaxAbsForceN = 1e12;

  using Limits = HypothesisSpaceLimits;

  struct Entry {
    std::string source;
    HypothesisType type = HypothesisType::kRegular;
    double likelihood = 0.0;
    double t_s = 0.0;
    bool has_force = false;
    Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  };

  struct VoxelState {
    VoxelIndex index;
    Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
    double fused_likelihood = 0.0;  ///< Eq. 4.14 over the entries
    bool candidate = false;  ///< ≥ 1 regular entry and no null entry
    std::vector<Entry> entries;  ///< in source registration order
  };

  /// Throws InputError unless voxel_size_m lies in [kMinVoxelSizeM, kMaxVoxelSizeM] (voxel_grid.hpp)
  /// and the limits are valid.
  explicit HypothesisSpace(double voxel_size_m = kDefaultVoxelSizeM, const Limits& limits = {});
  ~HypothesisSpace();
  HypothesisSpace(HypothesisSpace&&) noexcept;
  HypothesisSpace& operator=(HypothesisSpace&&) noexcept;

  [[nodiscard]] double voxel_size_m() const;
  [[nodiscard]] const Limits& limits() const;

  /// Index of a registered source, or −1.
  [[nodiscard]] int find_source(std::string_view name) const;
  /// Registers a source (or returns its index). Throws InputError past kMaxSources or for "".
  int register_source(const std::string& name);
  /// Registers every name not yet known, all or none (InputError, std::bad_alloc: nothing changed).
  void register_sources(const std::vector<std::string>& names);
  [[nodiscard]] const std::vector<std::string>& source_names() const;

  /// When entries expire: every entry with now_s − t > timeout_s.
  struct Expiry {
    double now_s = 0.0;
    double timeout_s = 0.0;
  };

  /// Checks the cloud (sizes, type, finite values, likelihood in [0, 1], |force| ≤ kMaxAbsForceN,
  /// coordinates in range, Limits); throws InputError naming the first offending point or the limit. Strong guarantee: when
  /// it throws (InputError or std::bad_alloc) the space is unchanged. Otherwise, in this order: registers
  /// the source if new; expires entries at `expire_first` if given; removes every entry of the source
  /// if cloud.replace; merges the cloud's points per voxel and sets (voxel, source) to
  /// (likelihood, t, type[, force]) in each of those voxels, where a null entry deletes every other
  /// entry of its voxel, and a regular or support entry is not stored in a voxel holding another
  /// source's null. Time order is the caller's concern.
  void add_cloud(const HypothesisCloudView& cloud, std::optional<Expiry> expire_first = std::nullopt);

  /// Removes every entry with now_s − t > timeout_s, and voxels left with no entry.
  void expire(double now_s, double timeout_s);

  /// Removes every entry of the source at once (a detached source); unknown names are ignored.
  void remove_source_entries(std::string_view source);

  /// Removes all entries and voxels; keeps the registered sources.
  void clear();

  [[nodiscard]] std::size_t voxel_count() const;  ///< voxels that hold at least one entry
  [[nodiscard]] std::size_t entry_count() const;  ///< (voxel, source) entries

  /// The voxel containing p, or nullopt when it holds no entry (or p is outside the grid).
  [[nodiscard]] std::optional<VoxelState> voxel_at(const Eigen::Vector3d& p_m) const;

  /// One live voxel, fused (Eq. 4.14): what a viewer or an exporter needs.
  struct FusedVoxel {
    VoxelIndex index;
    Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
    double fused_likelihood = 0.0;
    bool candidate = false;  ///< ≥ 1 regular entry and no null entry
  };
  /// Every live voxel, in slot order (the order of first arrival, kept by compaction).
  [[nodiscard]] std::vector<FusedVoxel> voxels() const;

  /// Voxel slots held, emptied ones not yet compacted included: the space's memory is about
  /// slot_count() × (16 + 17 × sources) bytes plus the index.
  [[nodiscard]] std::size_t slot_count() const;

  /// Bytes of add_cloud's scratch held between clouds (capacities of its per-point and per-voxel
  /// buffers): what Limits::kept_scratch_points bounds.
  [[nodiscard]] std::size_t scratch_bytes() const;

  /// Keeps the candidate voxels that pass threshold τ (H ≥ τ − kThresholdTolerance) marked as the
  /// space changes, so that condense() with that τ reads a byte per voxel, eight at a time, instead
  /// of its likelihood. Speed only: condense() gives the same contacts for any τ. The Integrator
  /// sets its condensation's. O(slots).
  void set_candidate_threshold(double threshold);

 private:
  friend std::vector<Contact> condense(const HypothesisSpace&, const CondensationConfig&, CondensationWorkspace&);

  void check_source_limit(const std::string& name) const;
  static void check_expiry(const Expiry& expiry);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace contactfuse
