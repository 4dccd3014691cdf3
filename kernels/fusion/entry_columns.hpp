// kernels/entry_columns — the per-source entry columns of the hypothesis space, as read-only spans.
//
// The space keeps one column per source, indexed by voxel slot: column s, slot i is source s's entry
// in voxel i (seed §4.2.1: per-voxel lists of likelihoods, timestamps and sources). A zero flag byte
// means "no entry". Fusion loops (Eq. 4.14) walk these columns directly.
//
// Thread-safety: views into a HypothesisSpace's columns; valid until its next non-const call.
#pragma once

#include <cstdint>
#include <span>

namespace contactfuse {

/// Bits of an entry's flag byte. Exactly one type bit is set in a present entry: bit t for
/// HypothesisType t (regular 0, support 1, null 2; the core maps them).
enum EntryFlag : std::uint8_t {
  kEntryRegular = 1u << 0,
  kEntrySupport = 1u << 1,
  kEntryNull = 1u << 2,
  kEntryHasForce = 1u << 3,
};

struct SourceColumnView {
  std::span<const std::uint8_t> flags;  ///< EntryFlag bits; 0 = no entry
  std::span<const double> likelihood;  ///< p of the entry
  std::span<const double> t_s;  ///< log time the entry was written [s]
  std::span<const double> fx_n, fy_n, fz_n;  ///< force [N]; empty if the source never sent force
};

}  // namespace contactfuse
