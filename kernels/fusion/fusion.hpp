// kernels/fusion — the fused state of one voxel from its per-source entries.
//
//   fuse_voxel(columns, slot) -> FusedVoxel   H = 1 − Π(1 − p) (Eq. 4.14), type bits, source mask
//   is_contact_candidate(fused)               ≥ 1 regular entry and no null entry (§4.2.1)
//   voxel_force(columns, slot, out)           likelihood-weighted mean force of the entries with force
//
// Sources are visited in index order, so the product is the same floating-point value every time.
// Pure, thread-safe.
#pragma once

#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "fusion/entry_columns.hpp"

namespace contactfuse::kernels {

struct FusedVoxel {
  double likelihood = 0.0;  ///< H of Eq. 4.14
  std::uint8_t types = 0;  ///< OR of the entries' EntryFlag bits
  std::uint64_t sources = 0;  ///< bit s set when source s has an entry
};

inline FusedVoxel fuse_voxel(std::span<const SourceColumnView> columns, std::size_t slot) {
  double complement = 1.0;  // Π(1 − p): the probability that no source saw a contact here
  FusedVoxel out;
  for (std::size_t s = 0; s < columns.size(); ++s) {
    const std::uint8_t f = columns[s].flags[slot];
    if (f == 0) continue;
    complement *= 1.0 - columns[s].likelihood[slot];
    out.types |= f;
    out.sources |= std::uint64_t{1} << s;
  }
  out.likelihood = 1.0 - complement;  // Eq. 4.14
  return out;
}

constexpr bool is_contact_candidate(const FusedVoxel& v) {
  // Support alone is discarded; null vetoes whatever it fuses with (§4.2.1).
  return (v.types & kEntryRegular) != 0 && (v.types & kEntryNull) == 0;
}

/// Alg. 4.1 weightedMean over the voxel's entries that carry a force; returns false when none does.
/// With zero total likelihood every such entry counts the same.
inline bool voxel_force(std::span<const SourceColumnView> columns, std::size_t slot, Eigen::Vector3d& out) {
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero(), plain = Eigen::Vector3d::Zero();
  double weight = 0.0;
  int count = 0;
  for (const SourceColumnView& c : columns) {
    if ((c.flags[slot] & kEntryHasForce) == 0) continue;
    const Eigen::Vector3d f(c.fx_n[slot], c.fy_n[slot], c.fz_n[slot]);
    weighted += c.likelihood[slot] * f;
    plain += f;
    weight += c.likelihood[slot];
    ++count;
  }
  if (count == 0) return false;
  out = weight > 0.0 ? Eigen::Vector3d(weighted / weight) : Eigen::Vector3d(plain / count);
  return true;
}

}  // namespace contactfuse::kernels
