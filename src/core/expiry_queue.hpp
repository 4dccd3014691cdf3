// contactfuse — one source's entries in time order, so that expiry (fusion rule 5) visits only what
// expires instead of scanning every slot of every source each cloud.
//
//   queue.reserve_push(n)            room for a cloud of n voxels (may throw std::bad_alloc)
//   queue.push(t_s, slots)           the slots a cloud at t_s wrote; never allocates after reserve_push
//   queue.pop_expired(now, T, f)     f(slot) for every queued slot of a batch with now − t > T, then
//                                    forgets those batches
//   queue.remap(old_to_new)          after the space compacts its slots
//   queue.rebuild(flags, t_s)        from the column itself: sorted, no stale items
//   queue.drop_stale(flags, t_s)     keeps only the items that still name their entry: linear, in place
//
// The queue is a hint, never the truth: f must check the column (an entry written again later has a
// newer time; one removed by a null, a replace or a detach has no flag). A slot may be queued more
// than once. Batches must arrive in non-decreasing time for pop_expired to find every expired entry;
// a batch older than the newest one makes the queue unordered, and the owner then scans the column
// and rebuilds (HypothesisSpace allows any time order; the Integrator enforces it).
//
// Memory: 4 bytes a queued slot plus 16 a batch. Slots written again stay queued (stale) until their
// batch expires, so the owner drops them when pending() outgrows its slot count (hypothesis_space.cpp).
//
// Thread-safety: not thread-safe; one queue per source column, changed with the space.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace contactfuse {

class ExpiryQueue {
 public:
  [[nodiscard]] bool ordered() const { return ordered_; }
  /// Queued slots not yet popped, stale ones included.
  [[nodiscard]] std::size_t pending() const { return slots_.size() - head_slot_; }

  void reserve_push(std::size_t n);
  /// Appends a batch; a batch older than the newest one clears the queue and makes it unordered.
  void push(double t_s, std::span<const std::uint32_t> slots) noexcept;

  template <class OnSlot>
  void pop_expired(double now_s, double timeout_s, OnSlot&& on_slot) {
    while (head_batch_ < batches_.size() && now_s - batches_[head_batch_].t_s > timeout_s) {
      const std::size_t end = batches_[head_batch_].end;
      for (std::size_t i = head_slot_; i < end; ++i) on_slot(slots_[i]);
      head_slot_ = end;
      ++head_batch_;
    }
    trim_front();
  }

  /// old_to_new[slot] is the slot's new number, or kernels::kNoSlot when it was dropped.
  void remap(std::span<const std::uint32_t> old_to_new) noexcept;
  /// Rebuilds from the column: every present entry once, in (time, slot) order. Builds aside, so
  /// std::bad_alloc leaves the queue as it was.
  void rebuild(std::span<const std::uint8_t> flags, std::span<const double> t_s);
  /// Drops, in place, every queued slot whose entry is gone or was written again since (its time is no
  /// longer the batch's), and repeats of a slot within a batch. Ordered queues only.
  void drop_stale(std::span<const std::uint8_t> flags, std::span<const double> t_s) noexcept;
  /// Empty and ordered: every entry of the source is gone.
  void clear() noexcept;

 private:
  struct Batch {
    double t_s;
    std::size_t end;  ///< one past its last slot in slots_
  };
  /// Drops the popped prefix in place once it is most of the storage (no allocation).
  void trim_front() noexcept;
  /// Rewrites the pending slots in place: keep(slot, batch time) gives the slot to keep or kNoSlot;
  /// with dedupe, repeats within a batch go too. Emptied batches merge away; no allocation.
  template <class Keep>
  void filter(Keep&& keep, bool dedupe) noexcept;

  std::vector<std::uint32_t> slots_;
  std::vector<Batch> batches_;
  std::size_t head_slot_ = 0, head_batch_ = 0;
  bool ordered_ = true;
};

}  // namespace contactfuse
