#include "contactfuse/core/hypothesis_space.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <utility>
#include <cmath>
#include <new>

#include "contactfuse/core/condensation.hpp"
#include "core/cloud_validation.hpp"
#include "fusion/fusion.hpp"
#include "grid/morton.hpp"
#include "core/hypothesis_space_impl.hpp"
#include "blocking.hpp"
#include "util/text_format.hpp"
#include "grid/reduce_by_slot.hpp"
#include "grid/voxelize.hpp"

namespace contactfuse {
namespace {

/// An entry's type bit (kernels' EntryFlag): bit t for HypothesisType t.
constexpr std::uint8_t entry_type_flag(HypothesisType type) {
  static_assert(kEntryRegular == 1u << static_cast<unsigned>(HypothesisType::kRegular) &&
                kEntrySupport == 1u << static_cast<unsigned>(HypothesisType::kSupport) &&
                kEntryNull == 1u << static_cast<unsigned>(HypothesisType::kNull));
  return static_cast<std::uint8_t>(1u << static_cast<unsigned>(type));
}

/// The public index of a voxel's code.
VoxelIndex voxel_index_of_code(std::uint64_t code) {
  const kernels::VoxelIndex k = kernels::decode_morton(code);
  return {k.x, k.y, k.z};
}

constexpr kernels::Blocking kBlocking = kernels::kSpaceUpdateBlocking;

/// For the loops that change the space: the body must be idempotent per element. If TBB cannot
/// allocate its tasks part-way (out of memory), the loop is finished serially, which allocates
/// nothing, and false tells the caller that its per-block counts are incomplete.
template <class Body>
bool for_blocks_to_the_end(std::size_t n, Body&& body) {
  try {
    kernels::for_blocks(kBlocking, n, body);
    return true;
  } catch (const std::bad_alloc&) {
    body(std::size_t{0}, n);
    return false;
  }
}

// Emptied slots are compacted away once they outnumber both this and the live voxels.
constexpr std::size_t kCompactMinDead = 1024;

}  // namespace

void SpaceColumn::reserve_for(std::size_t n) {
  reserve_geometric(flags, n), reserve_geometric(likelihood, n), reserve_geometric(t_s, n);
  if (force_allocated) reserve_geometric(fx, n), reserve_geometric(fy, n), reserve_geometric(fz, n);
}

void HypothesisSpace::Impl::compact() {
  std::vector<std::uint32_t> keep;
  keep.reserve(live_voxels);
  for (std::size_t i = 0; i < grid.size(); ++i)
    if (present[i] != 0) keep.push_back(static_cast<std::uint32_t>(i));
  std::vector<std::uint32_t> old_to_new(grid.size(), kernels::kNoSlot);
  for (std::size_t j = 0; j < keep.size(); ++j) old_to_new[keep[j]] = static_cast<std::uint32_t>(j);
  grid.compact(keep);  // may throw before it changes anything; nothing below allocates
  const auto gather = [&](auto& v) {  // shrinking in place never allocates
    if (v.empty()) return;
    for (std::size_t j = 0; j < keep.size(); ++j) v[j] = v[keep[j]];
    v.resize(keep.size());
  };
  gather(present), gather(nulls), gather(candidate_h), gather(above);
  local_of_slot.resize(keep.size(), kernels::kNoSlot);  // all kNoSlot between clouds
  for (SpaceColumn& c : columns) {
    gather(c.flags), gather(c.likelihood), gather(c.t_s), gather(c.fx), gather(c.fy), gather(c.fz);
    c.expiry.remap(old_to_new);
  }
}

void HypothesisSpace::Impl::recount() {
  entries = live_voxels = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    std::uint64_t here = 0, null_here = 0;
    for (std::size_t s = 0; s < columns.size(); ++s) {
      const std::uint64_t bit = std::uint64_t{1} << s;
      here |= columns[s].flags[i] != 0 ? bit : 0;
      null_here |= (columns[s].flags[i] & kEntryNull) != 0 ? bit : 0;
    }
    present[i] = here, nulls[i] = null_here;
    entries += static_cast<std::size_t>(std::popcount(here));
    live_voxels += here != 0;
    refresh(i);
  }
}

std::pair<std::size_t, std::size_t> HypothesisSpace::Impl::remove_entry(std::size_t s, std::size_t slot) {
  const std::uint64_t bit = std::uint64_t{1} << s;
  if ((present[slot] & bit) == 0) return {0, 0};
  columns[s].flags[slot] = 0;
  present[slot] &= ~bit, nulls[slot] &= ~bit;
  return {1, present[slot] == 0 ? 1 : 0};
}

void HypothesisSpace::Impl::remove_all_entries_of(std::size_t s) {
  std::atomic<std::size_t> gone{0}, emptied{0};
  const bool counted = for_blocks_to_the_end(grid.size(), [&](std::size_t begin, std::size_t end) {
    std::size_t g = 0, e = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const auto [removed, empty] = remove_entry(s, i);
      if (removed != 0) refresh(i);
      g += removed, e += empty;
    }
    gone += g, emptied += e;
  });
  columns[s].expiry.clear();
  if (!counted) return recount();
  entries -= gone.load(), live_voxels -= emptied.load();
}

std::optional<std::pair<std::size_t, std::size_t>> HypothesisSpace::Impl::expire_by_scan(std::size_t s, double now_s,
                                                                                         double timeout_s) {
  const SpaceColumn& c = columns[s];
  // Within the pass every slot belongs to one thread, so the masks are safe.
  std::atomic<std::size_t> gone{0}, empty{0};
  const bool counted = for_blocks_to_the_end(grid.size(), [&](std::size_t begin, std::size_t end) {
    std::size_t g = 0, e = 0;
    for (std::size_t i = begin; i < end; ++i) {
      if (c.flags[i] == 0 || !(now_s - c.t_s[i] > timeout_s)) continue;
      const auto [r, em] = remove_entry(s, i);
      refresh(i);
      g += r, e += em;
    }
    gone += g, empty += e;
  });
  if (!counted) return std::nullopt;
  return std::pair{gone.load(), empty.load()};
}

void HypothesisSpace::Impl::expire_entries(double now_s, double timeout_s) {
  std::size_t removed = 0, emptied = 0;
  bool counted = true;
  for (std::size_t s = 0; s < columns.size(); ++s) {
    SpaceColumn& c = columns[s];
    if (c.expiry.ordered()) {
      // Only the batches old enough to expire, each slot checked against the column (the queue may
      // hold slots written again since, or emptied by a null).
      c.expiry.pop_expired(now_s, timeout_s, [&](std::uint32_t slot) {
        if (c.flags[slot] == 0 || !(now_s - c.t_s[slot] > timeout_s)) return;
        const auto [r, e] = remove_entry(s, slot);
        refresh(slot);
        removed += r, emptied += e;
      });
      continue;
    }
    if (const auto counts = expire_by_scan(s, now_s, timeout_s)) {
      removed += counts->first, emptied += counts->second;
    } else {
      counted = false;
    }
    try {
      c.expiry.rebuild(c.flags, c.t_s);  // back to queued expiry
    } catch (const std::bad_alloc&) {  // stays unordered: the next expiry scans again
    }
  }
  if (counted) {
    entries -= removed, live_voxels -= emptied;
  } else {
    recount();
  }
}

void HypothesisSpace::Impl::compact_if_sparse() {
  const std::size_t dead = grid.size() - live_voxels;
  if (dead <= kCompactMinDead || dead <= live_voxels) return;
  try {
    compact();
  } catch (const std::bad_alloc&) {
  }
}

void HypothesisSpaceLimits::validate() const {
  if (max_cloud_points < 1) throw InputError("max_cloud_points must be at least 1, got 0");
  static_assert(kMostVoxels == std::size_t{kernels::kNoSlot} - 1, "slot numbers are 32-bit, kNoSlot marks none");
  if (max_voxels < 1 || max_voxels > kMostVoxels)
    throw InputError("max_voxels must lie in [1, " + std::to_string(kMostVoxels) + "], got " +
                     std::to_string(max_voxels));
}

void HypothesisSpaceLimits::check_cloud_points(std::size_t points) const {
  if (points > max_cloud_points)
    throw InputError("cloud of " + std::to_string(points) + " points is over the limit of " +
                     std::to_string(max_cloud_points) + " points a cloud (max_cloud_points)");
}

HypothesisSpace::HypothesisSpace(double voxel_size_m, const Limits& limits) {
  if (!valid_voxel_size(voxel_size_m))
    throw InputError("voxel size must lie in [" + format_number(kMinVoxelSizeM) + ", " + format_number(kMaxVoxelSizeM) +
                     "] m, got " + format_number(voxel_size_m));
  limits.validate();
  impl_ = std::make_unique<Impl>(voxel_size_m, limits);
}
HypothesisSpace::~HypothesisSpace() = default;
HypothesisSpace::HypothesisSpace(HypothesisSpace&&) noexcept = default;
HypothesisSpace& HypothesisSpace::operator=(HypothesisSpace&&) noexcept = default;

double HypothesisSpace::voxel_size_m() const { return impl_->grid.voxel_size_m(); }
const HypothesisSpace::Limits& HypothesisSpace::limits() const { return impl_->limits; }

int HypothesisSpace::find_source(std::string_view name) const {
  const auto& names = impl_->names;
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

void HypothesisSpace::check_source_limit(const std::string& name) const {
  if (name.empty()) throw InputError("source id is empty");
  if (impl_->names.size() >= kMaxSources)
    throw InputError("source " + json_quoted(name) + " would be source number " + std::to_string(kMaxSources + 1) +
                     "; at most " + std::to_string(kMaxSources) + " sources are supported");
}

void HypothesisSpace::register_sources(const std::vector<std::string>& names) {
  std::vector<std::string> fresh;
  for (const std::string& name : names) {
    if (name.empty()) throw InputError("source id is empty");
    if (find_source(name) < 0 && std::find(fresh.begin(), fresh.end(), name) == fresh.end()) fresh.push_back(name);
  }
  if (impl_->names.size() + fresh.size() > kMaxSources)
    throw InputError("declaring " + std::to_string(fresh.size()) + " new sources would exceed the limit of " +
                     std::to_string(kMaxSources));
  std::vector<SpaceColumn> columns(fresh.size());
  for (SpaceColumn& c : columns) c.resize(impl_->grid.size());
  impl_->names.reserve(impl_->names.size() + fresh.size());
  impl_->columns.reserve(impl_->columns.size() + fresh.size());
  for (std::size_t i = 0; i < fresh.size(); ++i) {  // nothing below can throw
    impl_->names.push_back(std::move(fresh[i]));
    impl_->columns.push_back(std::move(columns[i]));
  }
}

int HypothesisSpace::register_source(const std::string& name) {
  if (const int s = find_source(name); s >= 0) return s;
  check_source_limit(name);
  SpaceColumn fresh;
  fresh.resize(impl_->grid.size());
  std::string copy = name;
  impl_->names.reserve(impl_->names.size() + 1);
  impl_->columns.reserve(impl_->columns.size() + 1);
  impl_->names.push_back(std::move(copy));  // nothing below can throw
  impl_->columns.push_back(std::move(fresh));
  return static_cast<int>(impl_->names.size() - 1);
}

const std::vector<std::string>& HypothesisSpace::source_names() const { return impl_->names; }

std::pair<std::size_t, std::size_t> HypothesisSpace::Impl::count_after(const std::optional<Expiry>& expiry,
                                                                       int replaced,
                                                                       std::span<const std::uint32_t> hit_slots,
                                                                       std::size_t misses) const {
  // A voxel survives when one of its entries is neither expired (the test of expire_entries) nor
  // the replaced source's.
  const auto survives = [&](std::size_t slot) {
    for (std::uint64_t bits = present[slot]; bits != 0; bits &= bits - 1) {
      const int k = std::countr_zero(bits);
      if (k == replaced) continue;
      if (expiry && expiry->now_s - columns[static_cast<std::size_t>(k)].t_s[slot] > expiry->timeout_s) continue;
      return true;
    }
    return false;
  };
  std::size_t kept = 0, added = misses;
  for (std::size_t slot = 0; slot < grid.size(); ++slot) kept += survives(slot) ? 1 : 0;
  for (const std::uint32_t slot : hit_slots) added += survives(slot) ? 0 : 1;
  return {kept, added};
}

namespace {

/// Rule 1's range check failed at point `bad`: the message names the point, the range and its extent in metres.
[[noreturn]] void throw_point_outside_space(const HypothesisCloudView& cloud, std::size_t bad, double voxel_size_m) {
  throw InputError("point " + std::to_string(bad) + " at (" + format_number(cloud.x_m[bad]) + ", " +
                   format_number(cloud.y_m[bad]) + ", " + format_number(cloud.z_m[bad]) +
                   ") m is outside the hypothesis space: voxel indices must lie in [" +
                   std::to_string(kernels::kVoxelIndexMin) + ", " + std::to_string(kernels::kVoxelIndexMax) +
                   "] per axis, about ±" + format_number(static_cast<double>(-kernels::kVoxelIndexMin) * voxel_size_m) +
                   " m at " + format_number(voxel_size_m) + " m voxels");
}

/// Rule 2's split: keeps only the keys of the points with no slot (point_slot), still in index order.
inline void keep_miss_keys(std::vector<kernels::CodeIndex>& keys, std::span<const std::uint32_t> point_slot) {
  const std::size_t np = keys.size();
  std::size_t w = 0;
  for (std::size_t i = 0; i < np; ++i) {  // the misses' keys, still in index order
    keys[w] = keys[i];
    w += point_slot[i] == kernels::kNoSlot ? 1 : 0;
  }
  keys.resize(w);
}

/// Prepare a known source's first force: its force columns, zero in the `slots` held, room for `total`.
inline void reserve_force_aside(std::size_t slots, std::size_t total, std::vector<double>& fx, std::vector<double>& fy,
                                std::vector<double>& fz) {
  fx.reserve(total), fy.reserve(total), fz.reserve(total);
  fx.resize(slots, 0.0), fy.resize(slots, 0.0), fz.resize(slots, 0.0);
}

/// Prepare the cloud's source's queue (rule 5 without a scan) for its `nv` slots; a new source's needs only room.
inline void prepare_expiry_queue(SpaceColumn& c, bool new_source, std::size_t total, std::size_t nv) {
  // The queue of the cloud's source: room for this cloud; a rebuild from its column when it is
  // unordered; when stale slots (written again since) have piled up past twice the slots, one pass
  // drops them (a source that rewrites its voxels every cloud would otherwise grow it without bound).
  if (!new_source) {
    if (!c.expiry.ordered()) {
      c.expiry.rebuild(c.flags, c.t_s);
    } else if (c.expiry.pending() > 2 * total + 4096) {
      c.expiry.drop_stale(c.flags, c.t_s);
    }
  }
  c.expiry.reserve_push(nv);
}

/// Commit a source's first force: the columns built aside (a known source's) or empty ones join col.
inline void install_force_columns(SpaceColumn& col, bool with_force, std::vector<double>& fx, std::vector<double>& fy,
                                  std::vector<double>& fz) {
  if (!fx.empty() || (with_force && !col.force_allocated)) {
    col.fx.swap(fx), col.fy.swap(fy), col.fz.swap(fz);
    col.force_allocated = true;
  }
}

}  // namespace

void HypothesisSpace::Impl::find_point_slots(std::span<const kernels::CodeIndex> keys) {
  const std::size_t np = keys.size();
  point_slot.resize(np);
  kernels::for_blocks(kBlocking, np, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) point_slot[i] = grid.find(keys[i].code);
  });
}

void HypothesisSpace::Impl::reduce_hits_by_slot(const kernels::CloudSpans& points) {
  if (local_of_slot.size() < grid.size()) local_of_slot.resize(grid.size(), kernels::kNoSlot);
  kernels::reduce_by_slot(point_slot, points, grid.size(), std::span(local_of_slot).first(grid.size()), hits,
                          slot_scratch);
}

void HypothesisSpace::Impl::reduce_to_voxels(std::vector<kernels::CodeIndex>& keys, const kernels::CloudSpans& points) {
  // Rule 2 in two halves. Each point's voxel is looked up in parallel. Points whose voxel already has
  // a slot are reduced by slot, with no sort (kernels/reduce_by_slot): the steady state of a stream,
  // where a cloud revisits the voxels of the last ones. Only the rest are sorted by code into new
  // voxels, appended in code order at the commit (place_cloud_voxels), so slot numbers do not depend
  // on the schedule. Either way a voxel's sums run over its points in index order, as a sort of the
  // whole cloud would have them.
  find_point_slots(keys);
  keep_miss_keys(keys, point_slot);
  kernels::group_voxels(keys, points, voxels, scratch);
  reduce_hits_by_slot(points);
}

void HypothesisSpace::Impl::check_voxel_limit(const std::optional<Expiry>& expiry, int replaced, std::size_t misses,
                                              std::size_t nv) const {
  // Limits. The cloud's hits in emptied slots come back as voxels too, so live + misses + those is
  // what the space would hold at most. Only past the limit is the exact count taken: what survives
  // the cloud's own expiry (rule 5) and replacement (rule 7), and the cloud's voxels not among it.
  // live + every cloud voxel bounds that again without a look at the hits: the steady state stops here.
  if (live_voxels + nv > limits.max_voxels) {
    std::size_t revived = 0;
    for (const std::uint32_t slot : hits.slots) revived += present[slot] == 0 ? 1 : 0;
    if (live_voxels + misses + revived > limits.max_voxels) {
      const auto [kept, added] = count_after(expiry, replaced, hits.slots, misses);
      if (kept + added > limits.max_voxels)
        throw InputError("cloud would add " + std::to_string(added) + " voxels to the " + std::to_string(kept) +
                         " held, over the limit of " + std::to_string(limits.max_voxels) + " voxels (max_voxels)");
    }
  }
}

void HypothesisSpace::Impl::reserve_for_cloud(std::size_t total, std::size_t nv) {
  grid.reserve(total);  // the grid's contents do not change: only its capacity
  reserve_geometric(present, total);
  reserve_geometric(nulls, total);
  reserve_geometric(candidate_h, total);
  reserve_geometric(above, total);
  reserve_geometric(local_of_slot, total);
  slot_of.resize(nv);
  for (SpaceColumn& c : columns) c.reserve_for(total);
}

void HypothesisSpace::Impl::prepare_new_source(std::string_view source, bool with_force, std::size_t total,
                                               SpaceColumn& fresh, std::string& name) {
  fresh.force_allocated = with_force;
  fresh.resize(total);
  name = source;
  names.reserve(names.size() + 1);
  columns.reserve(columns.size() + 1);
}

int HypothesisSpace::Impl::add_prepared_source(std::string&& name, SpaceColumn&& fresh) {
  names.push_back(std::move(name));  // into the capacity prepare_new_source reserved: no allocation
  columns.push_back(std::move(fresh));
  return static_cast<int>(names.size() - 1);
}

void HypothesisSpace::Impl::place_cloud_voxels(std::size_t hit_count, std::size_t misses, std::size_t total) {
  std::copy(hits.slots.begin(), hits.slots.end(), slot_of.begin());
  for (std::size_t j = 0; j < misses; ++j) slot_of[hit_count + j] = grid.append(voxels.codes[j]);
  present.resize(total, 0), nulls.resize(total, 0), candidate_h.resize(total, -1.0), above.resize(total, 0);
  local_of_slot.resize(total, kernels::kNoSlot);
  for (SpaceColumn& c : columns) c.resize(total);
}

inline void HypothesisSpace::Impl::discard_entry(std::size_t s, std::size_t slot, std::size_t& removed,
                                                 std::size_t& emptied) {
  const auto [r, e] = remove_entry(s, slot);  // own older entry: replaced, then discarded
  if (r != 0) refresh(slot);
  removed += r, emptied += e;
}

inline void HypothesisSpace::Impl::delete_other_entries(std::uint64_t own, std::size_t slot, std::size_t& removed,
                                                        std::size_t& emptied) {
  for (std::uint64_t others = present[slot] & ~own; others != 0; others &= others - 1) {
    const auto [r, e] = remove_entry(static_cast<std::size_t>(std::countr_zero(others)), slot);
    removed += r, emptied += e;  // never empties it: a null of s is about to be written
  }
}

inline void HypothesisSpace::Impl::write_voxel_values(SpaceColumn& col, std::size_t slot, std::size_t j,
                                                      std::size_t hit_count, bool with_force) {
  if (j < hit_count) {  // voxels that had a slot first, then the new ones
    col.likelihood[slot] = hits.likelihood[j];
    if (with_force) col.fx[slot] = hits.fx[j], col.fy[slot] = hits.fy[j], col.fz[slot] = hits.fz[j];
  } else {
    const std::size_t k = j - hit_count;
    col.likelihood[slot] = voxels.likelihood[k];
    if (with_force) col.fx[slot] = voxels.fx[k], col.fy[slot] = voxels.fy[k], col.fz[slot] = voxels.fz[k];
  }
}

void HypothesisSpace::Impl::store_cloud_entries(const HypothesisCloudView& cloud, std::size_t s, std::size_t hit_count,
                                                bool with_force) {
  // Rules 3 and 4, per voxel of the cloud: (voxel, s) ← (likelihood, t, type[, force]); a null entry
  // deletes every other entry of its voxel, and a regular or support entry in a voxel holding another
  // source's null is not stored. Voxels of one cloud are distinct slots, so the writes
  // do not race.
  SpaceColumn& col = columns[s];
  const std::uint64_t own = std::uint64_t{1} << s;
  const bool is_null = cloud.type == HypothesisType::kNull;
  const std::uint8_t flags = static_cast<std::uint8_t>(entry_type_flag(cloud.type) | (with_force ? kEntryHasForce : 0));
  std::atomic<std::size_t> added_total{0}, removed_total{0}, woken_total{0}, emptied_total{0};
  const bool counted = for_blocks_to_the_end(slot_of.size(), [&](std::size_t begin, std::size_t end) {
    std::size_t added = 0, removed = 0, woken = 0, emptied = 0;
    for (std::size_t j = begin; j < end; ++j) {
      const std::uint32_t slot = slot_of[j];
      if (!is_null && (nulls[slot] & ~own) != 0) {  // discarded by another source's null
        discard_entry(s, slot, removed, emptied);
        continue;
      }
      // deletes every other entry of the voxel, other sources' nulls included
      if (is_null) delete_other_entries(own, slot, removed, emptied);
      if ((present[slot] & own) == 0) {
        ++added;
        if (present[slot] == 0) ++woken;
      }
      present[slot] |= own;
      nulls[slot] = is_null ? (nulls[slot] | own) : (nulls[slot] & ~own);
      col.flags[slot] = flags;
      col.t_s[slot] = cloud.t_s;
      write_voxel_values(col, slot, j, hit_count, with_force);
      refresh(slot);
    }
    added_total += added, removed_total += removed, woken_total += woken, emptied_total += emptied;
  });
  col.expiry.push(cloud.t_s, slot_of);  // reserved by prepare_expiry_queue; discarded slots are checked when popped
  if (counted) {
    entries = entries + added_total.load() - removed_total.load();
    live_voxels = live_voxels + woken_total.load() - emptied_total.load();
  } else {
    recount();
  }
}

void HypothesisSpace::add_cloud(const HypothesisCloudView& cloud, std::optional<Expiry> expire_first) {
  Impl& m = *impl_;
  if (expire_first) check_expiry(*expire_first);
  m.limits.check_cloud_points(cloud.size());  // before any scratch is taken for it
  // A cloud past kept_scratch_points gives its scratch back when it is done, fused or refused.
  struct ReleaseLargeScratch {
    Impl& m;
    bool large;
    ~ReleaseLargeScratch() {
      if (large) m.release_scratch();
    }
  } release{m, cloud.size() > m.limits.kept_scratch_points};
  validate_cloud(cloud);
  const kernels::CloudSpans spans{cloud.x_m,  cloud.y_m,  cloud.z_m, cloud.likelihood,
                                  cloud.fx_n, cloud.fy_n, cloud.fz_n};
  auto& keys = m.scratch.keys;
  if (const std::size_t bad = kernels::voxel_keys(spans, m.grid.voxel_size_m(), keys); bad != kernels::kAllInRange)
    throw_point_outside_space(cloud, bad, m.grid.voxel_size_m());

  m.reduce_to_voxels(keys, spans);  // rule 2

  // Prepare. Everything that can throw — a bad source, a full space, an allocation — happens before
  // the first change to the space, so a failed call leaves it exactly as it was.
  int s = find_source(cloud.source);
  const bool new_source = s < 0;
  if (new_source) check_source_limit(std::string(cloud.source));

  const std::size_t hits = m.hits.size(), misses = m.voxels.size(), nv = hits + misses;
  m.check_voxel_limit(expire_first, cloud.replace ? s : -1, misses, nv);
  if (m.grid.size() + misses > m.limits.max_voxels && m.grid.size() > m.live_voxels) {
    // The slots, emptied ones included, would pass the limit: compact (the voxels stay, in their
    // order) and look the cloud up again. That call does not come back here (slots = live voxels
    // then), and it passes the check above as this one did: only std::bad_alloc can stop it.
    m.compact();
    add_cloud(cloud, expire_first);
    return;
  }
  const std::size_t total = m.grid.size() + misses;
  const bool with_force = cloud.has_force();
  m.reserve_for_cloud(total, nv);
  SpaceColumn fresh;  // the new source's column, complete before it joins the space
  std::string name;
  if (new_source) m.prepare_new_source(cloud.source, with_force, total, fresh, name);
  std::vector<double> fx, fy, fz;  // a known source's first force: its force columns, built aside
  if (with_force && !new_source && !m.columns[static_cast<std::size_t>(s)].force_allocated)
    reserve_force_aside(m.grid.size(), total, fx, fy, fz);
  prepare_expiry_queue(new_source ? fresh : m.columns[static_cast<std::size_t>(s)], new_source, total, nv);

  // Commit: no allocation and nothing that throws from here on.
  if (new_source) s = m.add_prepared_source(std::move(name), std::move(fresh));
  const auto s_index = static_cast<std::size_t>(s);
  install_force_columns(m.columns[s_index], with_force, fx, fy, fz);
  m.place_cloud_voxels(hits, misses, total);

  // Fusion rules 5 and 7, in this order: what has expired at the cloud's time can no longer discard
  // or be discarded, and a replacing source's earlier belief is gone before its new one arrives.
  if (expire_first) m.expire_entries(expire_first->now_s, expire_first->timeout_s);
  if (cloud.replace) m.remove_all_entries_of(s_index);

  m.store_cloud_entries(cloud, s_index, hits, with_force);  // rules 3 and 4
  m.compact_if_sparse();
}

void HypothesisSpace::check_expiry(const Expiry& expiry) {
  if (std::isnan(expiry.now_s)) throw InputError("expiry time is NaN");
  if (!(std::isfinite(expiry.timeout_s) && expiry.timeout_s >= 0.0))
    throw InputError("timeout must be a finite number >= 0 s, got " + format_number(expiry.timeout_s));
}

void HypothesisSpace::expire(double now_s, double timeout_s) {
  impl_->expire_entries(now_s, timeout_s);
  impl_->compact_if_sparse();
}

void HypothesisSpace::remove_source_entries(std::string_view source) {
  if (const int s = find_source(source); s >= 0) {
    impl_->remove_all_entries_of(static_cast<std::size_t>(s));
    impl_->compact_if_sparse();
  }
}

void HypothesisSpace::clear() {
  Impl& m = *impl_;
  m.grid.clear(), m.present.clear(), m.nulls.clear(), m.candidate_h.clear(), m.above.clear();
  m.local_of_slot.clear();
  for (SpaceColumn& c : m.columns) c.resize(0), c.expiry.clear();
  m.live_voxels = m.entries = 0;
}

std::size_t HypothesisSpace::voxel_count() const { return impl_->live_voxels; }
std::size_t HypothesisSpace::entry_count() const { return impl_->entries; }

std::optional<HypothesisSpace::VoxelState> HypothesisSpace::voxel_at(const Eigen::Vector3d& p_m) const {
  const Impl& m = *impl_;
  std::uint64_t code;
  if (!m.grid.code_of(p_m, code)) return std::nullopt;
  const std::uint32_t slot = m.grid.find(code);
  if (slot == kernels::kNoSlot || m.present[slot] == 0) return std::nullopt;

  const kernels::FusedVoxel fused = kernels::fuse_voxel(m.column_views(), slot);
  VoxelState out;
  out.index = voxel_index_of_code(code);
  out.centre_m = m.grid.centre(code);
  out.fused_likelihood = fused.likelihood;
  out.candidate = kernels::is_contact_candidate(fused);
  for (std::size_t s = 0; s < m.columns.size(); ++s) {
    const SpaceColumn& c = m.columns[s];
    const std::uint8_t f = c.flags[slot];
    if (f == 0) continue;
    Entry e;
    e.source = m.names[s];
    e.type = (f & kEntryNull)      ? HypothesisType::kNull
             : (f & kEntrySupport) ? HypothesisType::kSupport
                                   : HypothesisType::kRegular;
    e.likelihood = c.likelihood[slot];
    e.t_s = c.t_s[slot];
    e.has_force = (f & kEntryHasForce) != 0;
    if (e.has_force) e.force_n = {c.fx[slot], c.fy[slot], c.fz[slot]};
    out.entries.push_back(std::move(e));
  }
  return out;
}

std::vector<HypothesisSpace::FusedVoxel> HypothesisSpace::voxels() const {
  const Impl& m = *impl_;
  const std::vector<SourceColumnView> views = m.column_views();
  std::vector<FusedVoxel> out;
  out.reserve(m.live_voxels);
  for (std::size_t slot = 0; slot < m.grid.size(); ++slot) {
    if (m.present[slot] == 0) continue;
    const std::uint64_t code = m.grid.codes()[slot];
    const kernels::FusedVoxel fused = kernels::fuse_voxel(views, slot);
    out.push_back(
        {voxel_index_of_code(code), m.grid.centre(code), fused.likelihood, kernels::is_contact_candidate(fused)});
  }
  return out;
}

std::size_t HypothesisSpace::slot_count() const { return impl_->grid.size(); }

std::size_t HypothesisSpace::scratch_bytes() const { return impl_->scratch_bytes(); }

namespace {
template <class T>
std::size_t bytes_of(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

std::size_t HypothesisSpace::Impl::scratch_bytes() const {
  return bytes_of(voxels.codes) + bytes_of(voxels.likelihood) + bytes_of(voxels.fx) + bytes_of(voxels.fy) +
         bytes_of(voxels.fz) + bytes_of(hits.slots) + bytes_of(hits.likelihood) + bytes_of(hits.fx) +
         bytes_of(hits.fy) + bytes_of(hits.fz) + bytes_of(scratch.keys) + bytes_of(scratch.sort_buffer) +
         bytes_of(scratch.sort_counts) + bytes_of(scratch.run_begin) + bytes_of(slot_scratch.entries) +
         bytes_of(slot_scratch.block_counts) + bytes_of(slot_scratch.touched) + bytes_of(slot_scratch.order) +
         bytes_of(slot_scratch.sums) + bytes_of(slot_scratch.part_begin) + bytes_of(slot_scratch.part_voxels) +
         bytes_of(slot_scratch.out_begin) + bytes_of(point_slot) + bytes_of(slot_of);
}

void HypothesisSpace::Impl::release_scratch() {
  voxels = {}, hits = {}, scratch = {}, slot_scratch = {};
  std::vector<std::uint32_t>().swap(point_slot);
  std::vector<std::uint32_t>().swap(slot_of);
}

void HypothesisSpace::set_candidate_threshold(double threshold) {
  Impl& m = *impl_;
  const double keep_from = threshold - kThresholdTolerance;  // as condense() computes it
  m.above_from = keep_from;
  for (std::size_t slot = 0; slot < m.grid.size(); ++slot) m.above[slot] = m.candidate_h[slot] >= keep_from ? 1 : 0;
}

}  // namespace contactfuse
