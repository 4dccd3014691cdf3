#include "grid/reduce_by_slot.hpp"

#include <algorithm>
#include <bit>
#include <utility>

#include "blocking.hpp"
#include "grid/hash_index.hpp"

namespace contactfuse::kernels {
namespace {

using Entry = SlotReduceScratch::Entry;

/// Fixed-grain loop over [0, n): the partition's blocks and the parts. Fixed blocks keep every offset
/// independent of the thread count.
template <class Body>
void for_each_index(std::size_t n, Body&& body) {
  parallel_range(n, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) body(b);
  });
}

/// Reduces one part: entries [begin, end), whose slots lie in [slot_lo, slot_hi). Writes the part's
/// voxels met (touched, sums) and their slot order (order) from `begin` on, and returns their count.
std::uint32_t reduce_part(SlotReduceScratch& s, const CloudSpans& points, bool with_force, std::size_t begin,
                          std::size_t end, std::size_t slot_lo, std::size_t slot_hi, bool in_slot_order,
                          std::span<std::uint32_t> local_of_slot) {
  std::uint32_t met = 0;
  for (std::size_t k = begin; k < end; ++k) {  // in index order: the partition is stable
    const Entry& e = s.entries[k];
    std::uint32_t local = local_of_slot[e.slot];
    if (local == kNoSlot) {
      local = met++;
      local_of_slot[e.slot] = local;
      s.touched[begin + local] = e.slot;
      s.sums[begin + local] = VoxelSums{};
    }
    detail::add_point(s.sums[begin + local], e.p, points, e.index, with_force);
  }
  // Slot order: scan the part's slice when the voxels fill a sixteenth of it or more, else sort.
  // Unordered (a small cloud, in cache either way): the order of first points.
  std::uint32_t* order = s.order.data() + begin;
  if (!in_slot_order) {
    const std::uint32_t* touched = s.touched.data() + begin;
    for (std::uint32_t k = 0; k < met; ++k) order[k] = k, local_of_slot[touched[k]] = kNoSlot;
  } else if (slot_hi - slot_lo <= 16 * static_cast<std::size_t>(met)) {
    std::uint32_t k = 0;
    for (std::size_t slot = slot_lo; slot < slot_hi; ++slot) {
      const std::uint32_t local = local_of_slot[slot];
      if (local == kNoSlot) continue;
      order[k++] = local;
      local_of_slot[slot] = kNoSlot;  // as it was found
    }
  } else {
    std::uint32_t* touched = s.touched.data() + begin;
    for (std::uint32_t k = 0; k < met; ++k) order[k] = k;
    std::sort(order, order + met, [&](std::uint32_t a, std::uint32_t b) { return touched[a] < touched[b]; });
    for (std::uint32_t k = 0; k < met; ++k) local_of_slot[touched[k]] = kNoSlot;
  }
  return met;
}

}  // namespace

void reduce_by_slot(std::span<const std::uint32_t> point_slot, const CloudSpans& points, std::size_t slot_count,
                    std::span<std::uint32_t> local_of_slot, SlotVoxels& out, SlotReduceScratch& s) {
  const std::size_t n = point_slot.size();
  const bool with_force = !points.fx.empty();
  // Everything is sized before local_of_slot is first written, so nothing below allocates while
  // it is in use (an allocation failure leaves it as it was found).
  // Grown only: a stream alternating cloud sizes would otherwise re-initialise the tail every cloud.
  const auto at_least = [n](auto& v) {
    if (v.size() < n) v.resize(n);
  };
  at_least(s.entries), at_least(s.touched), at_least(s.order), at_least(s.sums);

  // 1. The points with a slot, as entries; from the cut-off on, partitioned stably by slot >> shift
  //    into parts of 2^shift consecutive slots.
  const bool partition = n >= kSlotReducePartitionCutoff && slot_count > 256;
  const int shift = partition ? std::max(0, static_cast<int>(std::bit_width(slot_count - 1)) - 8) : 0;
  const std::size_t parts = partition ? ((slot_count - 1) >> shift) + 1 : 1;
  s.part_begin.assign(parts + 1, 0);
  s.part_voxels.assign(parts, 0);
  s.out_begin.assign(parts + 1, 0);
  if (!partition) {
    std::size_t w = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (point_slot[i] == kNoSlot) continue;
      s.entries[w++] = {point_slot[i], static_cast<std::uint32_t>(i), points.likelihood[i]};
    }
    s.part_begin[1] = static_cast<std::uint32_t>(w);
  } else {
    const std::size_t blocks = (n + kRadixPartitionBlock - 1) / kRadixPartitionBlock;
    s.block_counts.resize(blocks);
    const auto block_end = [n](std::size_t b) { return std::min(n, (b + 1) * kRadixPartitionBlock); };
    for_each_index(blocks, [&](std::size_t b) {
      auto& count = s.block_counts[b];
      count.fill(0);
      for (std::size_t i = b * kRadixPartitionBlock; i < block_end(b); ++i)
        if (point_slot[i] != kNoSlot) ++count[point_slot[i] >> shift];
    });
    std::uint32_t sum = 0;
    for (std::size_t p = 0; p < parts; ++p) {
      s.part_begin[p] = sum;
      for (std::size_t b = 0; b < blocks; ++b) sum += std::exchange(s.block_counts[b][p], sum);
    }
    s.part_begin[parts] = sum;
    for_each_index(blocks, [&](std::size_t b) {
      auto& offset = s.block_counts[b];
      for (std::size_t i = b * kRadixPartitionBlock; i < block_end(b); ++i) {
        const std::uint32_t slot = point_slot[i];
        if (slot == kNoSlot) continue;
        s.entries[offset[slot >> shift]++] = {slot, static_cast<std::uint32_t>(i), points.likelihood[i]};
      }
    });
  }

  // 2. Each part on its own: its voxels met, in index order, then put in slot order.
  const auto reduce = [&](std::size_t p) {
    const std::size_t lo = p << shift, hi = partition ? std::min(slot_count, (p + 1) << shift) : slot_count;
    s.part_voxels[p] =
        reduce_part(s, points, with_force, s.part_begin[p], s.part_begin[p + 1], lo, hi, partition, local_of_slot);
  };
  if (partition) {
    for_each_index(parts, reduce);
  } else {
    reduce(0);
  }

  // 3. The parts' voxels, concatenated in part (so slot) order.
  for (std::size_t p = 0; p < parts; ++p) s.out_begin[p + 1] = s.out_begin[p] + s.part_voxels[p];
  const std::size_t m = s.out_begin[parts];
  out.slots.resize(m), out.likelihood.resize(m);
  out.fx.resize(with_force ? m : 0), out.fy.resize(with_force ? m : 0), out.fz.resize(with_force ? m : 0);
  const auto emit = [&](std::size_t p) {
    const std::size_t from = s.part_begin[p], to = s.out_begin[p];
    for (std::uint32_t k = 0; k < s.part_voxels[p]; ++k) {
      const std::size_t local = from + s.order[from + k];
      out.slots[to + k] = s.touched[local];
      detail::finish_voxel(s.sums[local], with_force, out, to + k);
    }
  };
  if (partition) {
    for_each_index(parts, emit);
  } else {
    emit(0);
  }
}

}  // namespace contactfuse::kernels
