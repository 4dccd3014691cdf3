#include "core/expiry_queue.hpp"

#include <algorithm>
#include <utility>

#include "core/morton_grid.hpp"
#include "grid/hash_index.hpp"

namespace contactfuse {

void ExpiryQueue::reserve_push(std::size_t n) {
  reserve_geometric(slots_, slots_.size() + n);
  reserve_geometric(batches_, batches_.size() + 1);
}

void ExpiryQueue::push(double t_s, std::span<const std::uint32_t> slots) noexcept {
  if (!ordered_) return;  // the owner scans this column and rebuilds
  if (head_batch_ < batches_.size() && t_s < batches_.back().t_s) {
    clear();
    ordered_ = false;
    return;
  }
  slots_.insert(slots_.end(), slots.begin(), slots.end());  // capacity reserved: no allocation
  if (head_batch_ < batches_.size() && batches_.back().t_s == t_s) {
    batches_.back().end = slots_.size();
  } else {
    batches_.push_back({t_s, slots_.size()});
  }
}

void ExpiryQueue::trim_front() noexcept {
  if (head_batch_ == batches_.size()) {  // all popped: start over at the front
    slots_.clear(), batches_.clear();
    head_slot_ = head_batch_ = 0;
    return;
  }
  if (head_slot_ < 4096 || 2 * head_slot_ < slots_.size()) return;
  slots_.erase(slots_.begin(), slots_.begin() + static_cast<std::ptrdiff_t>(head_slot_));
  batches_.erase(batches_.begin(), batches_.begin() + static_cast<std::ptrdiff_t>(head_batch_));
  for (Batch& b : batches_) b.end -= head_slot_;
  head_slot_ = head_batch_ = 0;
}

template <class Keep>
void ExpiryQueue::filter(Keep&& keep, bool dedupe) noexcept {
  std::size_t out = 0, in = head_slot_, kept_batches = 0;
  for (std::size_t b = head_batch_; b < batches_.size(); ++b) {
    const double t = batches_[b].t_s;
    const std::size_t first = out;
    for (; in < batches_[b].end; ++in)
      if (const std::uint32_t slot = keep(slots_[in], t); slot != kernels::kNoSlot) slots_[out++] = slot;
    if (dedupe) {  // order within a batch does not matter; sorting is in place
      const auto begin = slots_.begin() + static_cast<std::ptrdiff_t>(first);
      std::sort(begin, slots_.begin() + static_cast<std::ptrdiff_t>(out));
      out = static_cast<std::size_t>(std::unique(begin, slots_.begin() + static_cast<std::ptrdiff_t>(out)) -
                                     slots_.begin());
    }
    if (kept_batches > 0 && out == batches_[kept_batches - 1].end) continue;  // emptied: merged away
    batches_[kept_batches++] = {t, out};
  }
  slots_.resize(out), batches_.resize(kept_batches);  // shrinking: no allocation
  head_slot_ = head_batch_ = 0;
}

void ExpiryQueue::remap(std::span<const std::uint32_t> old_to_new) noexcept {
  filter([&](std::uint32_t slot, double) { return old_to_new[slot]; }, false);
}

void ExpiryQueue::drop_stale(std::span<const std::uint8_t> flags, std::span<const double> t_s) noexcept {
  // Clouds at the same time share a batch: a slot they all wrote is queued once per cloud, and each
  // copy still names its entry, so repeats go too.
  filter([&](std::uint32_t slot, double t) { return flags[slot] != 0 && t_s[slot] == t ? slot : kernels::kNoSlot; },
         true);
}

void ExpiryQueue::rebuild(std::span<const std::uint8_t> flags, std::span<const double> t_s) {
  std::vector<std::pair<double, std::uint32_t>> entries;
  for (std::size_t i = 0; i < flags.size(); ++i)
    if (flags[i] != 0) entries.emplace_back(t_s[i], static_cast<std::uint32_t>(i));
  std::sort(entries.begin(), entries.end());
  std::vector<std::uint32_t> slots;
  std::vector<Batch> batches;
  slots.reserve(entries.size());
  for (const auto& [t, slot] : entries) {
    slots.push_back(slot);
    if (batches.empty() || batches.back().t_s != t) batches.push_back({t, 0});
    batches.back().end = slots.size();
  }
  slots_.swap(slots), batches_.swap(batches);
  head_slot_ = head_batch_ = 0;
  ordered_ = true;
}

void ExpiryQueue::clear() noexcept {
  slots_.clear(), batches_.clear();
  head_slot_ = head_batch_ = 0;
  ordered_ = true;
}

}  // namespace contactfuse
