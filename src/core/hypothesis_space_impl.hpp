// Private: the hypothesis space's structure-of-arrays state, for hypothesis_space.cpp and the
// condensation loops (condensation.cpp), which read the columns directly.
//
// Layout: a Morton grid of voxel slots (src/morton_grid), and per slot two 64-bit masks (which sources
// have an entry, which of those are null) plus one column per source (flags, likelihood, timestamp,
// optional force) indexed by slot. No octree, no linked list: fusing a voxel is a walk down one row of
// at most kMaxSources columns (Eq. 4.14).
#pragma once

#include <bit>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "contactfuse/core/hypothesis_space.hpp"
#include "fusion/entry_columns.hpp"
#include "fusion/fusion.hpp"
#include "core/expiry_queue.hpp"
#include "core/morton_grid.hpp"
#include "grid/reduce_by_slot.hpp"
#include "grid/voxelize.hpp"

namespace contactfuse {

/// One source's entries, indexed by voxel slot. A zero flag byte means "no entry".
struct SpaceColumn {
  std::vector<std::uint8_t> flags;
  std::vector<double> likelihood, t_s;
  std::vector<double> fx, fy, fz;  // allocated when the source first sends a force
  bool force_allocated = false;
  ExpiryQueue expiry;  // the slots this source wrote, in time order (rule 5 without a scan)

  void resize(std::size_t n) {
    flags.resize(n, 0), likelihood.resize(n, 0.0), t_s.resize(n, 0.0);
    if (force_allocated) fx.resize(n, 0.0), fy.resize(n, 0.0), fz.resize(n, 0.0);
  }
  void reserve_for(std::size_t n);
};

struct HypothesisSpace::Impl {
  Impl(double voxel_size_m, const HypothesisSpace::Limits& l) : grid(voxel_size_m), limits(l) {}

  MortonGrid grid;  // slot ↔ voxel; the columns below are indexed by slot
  HypothesisSpace::Limits limits;
  std::vector<std::string> names;
  std::vector<SpaceColumn> columns;  // per source
  std::vector<std::uint64_t> present;  // slot → bit s set when source s has an entry there
  std::vector<std::uint64_t> nulls;  // slot → bit s set when that entry is a null (fusion rule 4)
  // slot → H of Eq. 4.14 if the voxel is a contact candidate, else −1: kept up to date as entries
  // change (refresh), so condensation thresholds it without fusing every slot each frame.
  std::vector<double> candidate_h;
  // slot → 1 when candidate_h ≥ above_from: the candidates of one threshold, so that a frame's
  // condensation reads a byte per slot (eight at a time) instead of a double. above_from is NaN (no
  // slot marked) until set_candidate_threshold().
  std::vector<std::uint8_t> above;
  double above_from = std::numeric_limits<double>::quiet_NaN();
  std::size_t live_voxels = 0;
  std::size_t entries = 0;
  // Reused between clouds so that a steady stream allocates nothing.
  kernels::VoxelizedCloud voxels;  // the cloud's new voxels (no slot yet), in code order
  kernels::SlotVoxels hits;  // the cloud's voxels that have a slot (order: kernels/grid/reduce_by_slot)
  kernels::VoxelizeScratch scratch;
  kernels::SlotReduceScratch slot_scratch;
  std::vector<std::uint32_t> point_slot;  // point → slot of its voxel, or kNoSlot
  std::vector<std::uint32_t> local_of_slot;  // slot → kNoSlot between clouds (reduce_by_slot's map)
  std::vector<std::uint32_t> slot_of;  // the cloud's voxels (hits, then new ones) → slot

  /// Capacities of the buffers above that a cloud's size sets (not local_of_slot: the space's).
  std::size_t scratch_bytes() const;
  /// Gives those buffers back (after a cloud of more than Limits::kept_scratch_points points).
  void release_scratch();

  /// Read-only views of every source's column, in source order, for the fusion loops.
  std::vector<SourceColumnView> column_views() const {
    std::vector<SourceColumnView> out;
    out.reserve(columns.size());
    for (const SpaceColumn& c : columns) out.push_back({c.flags, c.likelihood, c.t_s, c.fx, c.fy, c.fz});
    return out;
  }

  /// Recomputes candidate_h[slot] from the slot's entries, in source order: the same product as the
  /// column-by-column pass (absent sources multiply by exactly 1).
  void refresh(std::size_t slot) {
    double complement = 1.0;
    std::uint8_t types = 0;
    for (std::uint64_t bits = present[slot]; bits != 0; bits &= bits - 1) {
      const auto s = static_cast<std::size_t>(std::countr_zero(bits));
      complement *= 1.0 - columns[s].likelihood[slot];
      types |= columns[s].flags[slot];
    }
    const kernels::FusedVoxel fused{1.0 - complement, types, present[slot]};  // Eq. 4.14
    candidate_h[slot] = kernels::is_contact_candidate(fused) ? fused.likelihood : -1.0;
    above[slot] = candidate_h[slot] >= above_from ? 1 : 0;
  }

  /// Rule 5 for one source by a scan of its column (when its queue is unordered); returns
  /// {removed, emptied}, or nullopt when the counts were lost to an allocation failure.
  std::optional<std::pair<std::size_t, std::size_t>> expire_by_scan(std::size_t s, double now_s, double timeout_s);

  /// Drops emptied slots, keeping the order of the rest. Allocates (the kept list, the new index)
  /// before moving anything, so an allocation failure leaves the space as it was.
  void compact();

  /// {voxels kept, voxels added} if a cloud whose voxels are `hit_slots` (slots) and `misses` (new)
  /// were added after expiry at `expiry` and the removal of source `replaced`'s entries (−1: none).
  /// Reads only; O(slots × sources). add_cloud's exact limit check.
  std::pair<std::size_t, std::size_t> count_after(const std::optional<HypothesisSpace::Expiry>& expiry, int replaced,
                                                  std::span<const std::uint32_t> hit_slots, std::size_t misses) const;

  /// Counts entries and live voxels from the arrays themselves (after a loop's counts were lost).
  void recount();

  /// Removes source s's entry in `slot`, if any; returns {entries removed, voxels emptied}.
  std::pair<std::size_t, std::size_t> remove_entry(std::size_t s, std::size_t slot);

  /// Fusion rules 6 (detach) and 7 (replace): every entry of source s goes. Allocates nothing.
  void remove_all_entries_of(std::size_t s);

  /// Rule 5 (expiry): removes every entry with now_s − t > timeout_s. Allocates nothing; emptied slots
  /// stay until compact_if_sparse().
  void expire_entries(double now_s, double timeout_s);

  /// Drops emptied slots once they outnumber both kCompactMinDead and the live voxels. Out of memory
  /// leaves the space as it was (compact() allocates before it moves anything), only less compact.
  void compact_if_sparse();

  // add_cloud's steps, in its order (hypothesis_space.cpp). The inline ones are defined there only,
  // for its hot loop, and used nowhere else.

  /// Rule 2: the cloud's points (`keys` of rule 1) merged per voxel, into `hits` (voxels with a slot) and
  /// `voxels` (new ones, in code order). Writes scratch only, not the space.
  void reduce_to_voxels(std::vector<kernels::CodeIndex>& keys, const kernels::CloudSpans& points);
  /// Rule 2, first half: point_slot[i] = the slot of point i's voxel, or kNoSlot (a new voxel).
  void find_point_slots(std::span<const kernels::CodeIndex> keys);
  /// Rule 2 for the points whose voxel has a slot (point_slot): reduced by slot into `hits`.
  void reduce_hits_by_slot(const kernels::CloudSpans& points);
  /// max_voxels: throws InputError when the cloud's `nv` voxels (`misses` of them new) would pass it
  /// after expiry at `expiry` and the removal of source `replaced`'s entries (−1: none).
  void check_voxel_limit(const std::optional<HypothesisSpace::Expiry>& expiry, int replaced, std::size_t misses,
                         std::size_t nv) const;
  /// Prepare: capacity for `total` slots in every array and the slots of the cloud's `nv` voxels.
  void reserve_for_cloud(std::size_t total, std::size_t nv);
  /// Prepare a new source: its column `fresh` of `total` slots, its `name`, room in names and columns.
  void prepare_new_source(std::string_view source, bool with_force, std::size_t total, SpaceColumn& fresh,
                          std::string& name);
  /// Commit a new source prepared by prepare_new_source (no allocation); returns its index.
  int add_prepared_source(std::string&& name, SpaceColumn&& fresh);
  /// Commit: the cloud's voxels get their slots in slot_of, every array its length `total`.
  void place_cloud_voxels(std::size_t hit_count, std::size_t misses, std::size_t total);
  /// Rules 3 and 4 in every voxel of the cloud for source s, then its slots queued (rule 5), the counts.
  void store_cloud_entries(const HypothesisCloudView& cloud, std::size_t s, std::size_t hit_count, bool with_force);
  /// Rule 4, discard: source s's entry in a voxel holding another source's null goes, none is stored.
  inline void discard_entry(std::size_t s, std::size_t slot, std::size_t& removed, std::size_t& emptied);
  /// Rule 4, null: every entry of the voxel but the null's source's (bit `own`) goes.
  inline void delete_other_entries(std::uint64_t own, std::size_t slot, std::size_t& removed, std::size_t& emptied);
  /// Rule 3's values for the cloud's voxel j: its reduced likelihood (and force) into col at `slot`.
  inline void write_voxel_values(SpaceColumn& col, std::size_t slot, std::size_t j, std::size_t hit_count,
                                 bool with_force);
};

}  // namespace contactfuse
