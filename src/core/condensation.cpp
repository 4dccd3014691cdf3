// Contact condensation (seed §4.6.2) over the live candidates of a HypothesisSpace.
//
// Stages: keep the candidates with H ≥ τ (the space keeps each slot's fused H, Eq. 4.14, up to date
// as its entries change); group them (one group per voxel, one for all, or one per 26-connected
// component by union-find); reduce each group to a contact in slot order, so every sum is the same for
// any thread count; sort by descending mass.
#include "contactfuse/core/condensation.hpp"

#include <cmath>

#include <unordered_map>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstring>
#include <limits>
#include <numeric>

#include "contactfuse/core/hypothesis_space.hpp"
#include "core/hypothesis_space_impl.hpp"
#include "fusion/fusion.hpp"
#include "util/text_format.hpp"
#include "grid/morton.hpp"
#include "blocking.hpp"
#include "fusion/union_find.hpp"

namespace contactfuse {
namespace {

/// Candidates with H ≥ τ, in slot order. Slot order depends only on the input sequence (slots are
/// assigned serially, compaction is stable), so reducing in this order is thread-independent, and it
/// reads the source columns front to back.
struct Candidates {
  std::vector<std::uint64_t> codes;
  std::vector<std::uint32_t> slots;
  std::vector<double> likelihood;
  std::vector<std::uint64_t> sources;
  std::size_t size() const { return codes.size(); }
  void clear() { codes.clear(), slots.clear(), likelihood.clear(), sources.clear(); }
};

/// The workspace's contents, named here so that the stage functions below can take them.
struct Scratch {
  Candidates candidates;
  std::vector<std::uint32_t> group, roots, order;
  kernels::UnionFindScratch union_find;
  // Per-group sums of the reduction, reused from frame to frame.
  std::vector<double> group_mass;
  std::vector<std::uint32_t> rank;  // group -> its contact's index, or kDropped past max_contacts
  std::size_t dropped = 0;  // groups of the last call past max_contacts
  std::vector<std::uint64_t> source_mask, first_code;
  std::vector<Eigen::Vector3d> force_sum, force_plain;
  std::vector<double> force_weight, spread;
  std::vector<int> force_count;
  std::vector<SourceColumnView> columns;
};

}  // namespace

struct CondensationWorkspace::Buffers : Scratch {};

CondensationWorkspace::CondensationWorkspace() : buffers_(std::make_unique<Buffers>()) {}
CondensationWorkspace::~CondensationWorkspace() = default;
CondensationWorkspace::CondensationWorkspace(CondensationWorkspace&&) noexcept = default;
std::size_t CondensationWorkspace::contacts_dropped() const { return buffers_->dropped; }
CondensationWorkspace& CondensationWorkspace::operator=(CondensationWorkspace&&) noexcept = default;

namespace {

/// The slots whose candidate_h (H of a candidate voxel, kept up to date by the space; −1 otherwise)
/// reaches τ, in slot order.
/// What gather_candidates reads of the space (its Impl is private to the space and condense()).
struct SlotState {
  std::span<const std::uint64_t> codes, present;
  std::span<const double> candidate_h;
  std::span<const std::uint8_t> above;  ///< candidate_h ≥ above_from
  double above_from;
};

void gather_candidates(const SlotState& m, double threshold, Scratch& b) {
  const std::span<const std::uint64_t> codes = m.codes;
  Candidates& out = b.candidates;
  const std::size_t n = codes.size();
  const double keep_from = threshold - kThresholdTolerance;  // τ > 1e-12 > −1: drops the −1 marks too
  const auto take = [&](std::size_t i) {
    out.codes.push_back(codes[i]);
    out.slots.push_back(static_cast<std::uint32_t>(i));
    out.likelihood.push_back(m.candidate_h[i]);
    out.sources.push_back(m.present[i]);
  };
  if (keep_from == m.above_from) {
    // The space marks this threshold's candidates: eight slots a load, and most words are zero.
    out.clear();
    const std::uint8_t* above = m.above.data();
    std::size_t i = 0;
    // Byte k of a little-endian word is bits 8k..8k+7 (elsewhere the byte loop below does it all).
    for (; std::endian::native == std::endian::little && i + 8 <= n; i += 8) {
      std::uint64_t word;
      std::memcpy(&word, above + i, 8);
      for (; word != 0; word &= word - 1) take(i + static_cast<std::size_t>(std::countr_zero(word)) / 8);
    }
    for (; i < n; ++i)
      if (above[i] != 0) take(i);
    return;
  }
  out.codes.resize(n), out.slots.resize(n), out.likelihood.resize(n), out.sources.resize(n);
  // Branch-free: about half the slots pass, so a branch per slot would mispredict half the time.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    out.codes[kept] = codes[i];
    out.slots[kept] = static_cast<std::uint32_t>(i);
    out.likelihood[kept] = m.candidate_h[i];
    out.sources[kept] = m.present[i];
    kept += m.candidate_h[i] >= keep_from ? 1 : 0;
  }
  out.codes.resize(kept), out.slots.resize(kept), out.likelihood.resize(kept), out.sources.resize(kept);
}

/// group[i] for each candidate; groups numbered 0, 1, … in order of their first candidate.
std::size_t group_candidates(CondensationMethod method, Scratch& b) {
  const Candidates& candidates = b.candidates;
  const std::size_t n = candidates.size();
  std::vector<std::uint32_t>& group = b.group;
  group.assign(n, 0);
  std::size_t group_count = 0;
  switch (method) {
    case CondensationMethod::kCentroid: group_count = n == 0 ? 0 : 1; break;
    case CondensationMethod::kThreshold:
      std::iota(group.begin(), group.end(), 0u);
      group_count = n;
      break;
    case CondensationMethod::kCluster: {
      std::vector<std::uint32_t>& roots = b.roots;
      roots.resize(n);
      kernels::label_26_connected(candidates.codes, roots, b.union_find);
      // roots[i] is the smallest index of i's component, so a component is met first at its root.
      for (std::size_t i = 0; i < n; ++i)
        group[i] = roots[i] == i ? static_cast<std::uint32_t>(group_count++) : group[roots[i]];
      break;
    }
  }
  return group_count;
}

/// merge_radius_m: groups whose centroids lie within radius_m of each other become one (single linkage,
/// found through a hash of centroid cells of the radius: only the 27 cells around a centroid are
/// compared). Groups stay numbered in order of their first candidate, so the result is the same for
/// any order of comparison and any thread count.
std::size_t merge_near_groups(double radius_m, double voxel_m, std::size_t group_count, Scratch& b) {
  const Candidates& candidates = b.candidates;
  std::vector<std::uint32_t>& group = b.group;
  std::vector<Eigen::Vector3d> centroid(group_count, Eigen::Vector3d::Zero());
  std::vector<double> mass(group_count, 0.0);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const double h = candidates.likelihood[i];
    centroid[group[i]] += h * kernels::voxel_code_centre(candidates.codes[i], voxel_m), mass[group[i]] += h;
  }
  const auto cell_of = [&](const Eigen::Vector3d& c) {
    return Eigen::Vector3i(static_cast<int>(std::floor(c.x() / radius_m)),
                           static_cast<int>(std::floor(c.y() / radius_m)),
                           static_cast<int>(std::floor(c.z() / radius_m)));
  };
  const auto key_of = [](const Eigen::Vector3i& c) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.x()) & 0x1FFFFF) << 42) |
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.y()) & 0x1FFFFF) << 21) |
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.z()) & 0x1FFFFF));
  };
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  cells.reserve(group_count);
  for (std::size_t g = 0; g < group_count; ++g) {
    centroid[g] /= mass[g];  // τ > 0: every group has mass
    cells[key_of(cell_of(centroid[g]))].push_back(static_cast<std::uint32_t>(g));
  }
  std::vector<std::uint32_t> parent(group_count);
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t g = 0; g < group_count; ++g) {
    const Eigen::Vector3i c = cell_of(centroid[g]);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find(key_of(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells.end()) continue;
          for (const std::uint32_t q : it->second) {
            if (q <= g || (centroid[q] - centroid[g]).norm() > radius_m) continue;
            const std::uint32_t a = find(static_cast<std::uint32_t>(g)), r = find(q);
            if (a != r) parent[std::max(a, r)] = std::min(a, r);  // the smaller index stays the root
          }
        }
  }
  // Renumber in order of first candidate: a group's root is its smallest member, met first.
  std::vector<std::uint32_t> label(group_count, 0);
  std::size_t merged = 0;
  for (std::size_t g = 0; g < group_count; ++g) {
    const std::uint32_t r = find(static_cast<std::uint32_t>(g));
    label[g] = r == g ? static_cast<std::uint32_t>(merged++) : label[r];
  }
  for (std::uint32_t& g : group) g = label[g];
  return merged;
}

}  // namespace

void CondensationConfig::validate() const {
  if (method != CondensationMethod::kCluster && method != CondensationMethod::kCentroid &&
      method != CondensationMethod::kThreshold)
    throw InputError("method must be cluster, centroid or threshold, got " + std::to_string(static_cast<int>(method)));
  if (threshold && !(*threshold > 0.0 && *threshold <= 1.0))
    throw InputError("threshold must lie in (0, 1], got " + format_number(*threshold));
  if (!(std::isfinite(merge_radius_m) && merge_radius_m >= 0.0))
    throw InputError("merge_radius_m must be finite and >= 0, got " + format_number(merge_radius_m));
  if (max_contacts < 1) throw InputError("max_contacts must be at least 1, got 0");
}

std::vector<Contact> condense(const HypothesisSpace& space, const CondensationConfig& config) {
  CondensationWorkspace workspace;
  return condense(space, config, workspace);
}

std::vector<Contact> condense(const HypothesisSpace& space, const CondensationConfig& config,
                              CondensationWorkspace& workspace) {
  config.validate();
  const HypothesisSpace::Impl& m = *space.impl_;
  Scratch& b = *workspace.buffers_;
  std::vector<SourceColumnView>& columns = b.columns;
  columns.clear();
  for (const SpaceColumn& c : m.columns) columns.push_back({c.flags, c.likelihood, c.t_s, c.fx, c.fy, c.fz});
  gather_candidates({m.grid.codes(), m.present, m.candidate_h, m.above, m.above_from}, config.effective_threshold(), b);
  std::size_t group_count = group_candidates(config.method, b);
  if (config.method == CondensationMethod::kCluster && config.merge_radius_m > 0 && group_count > 1)
    group_count = merge_near_groups(config.merge_radius_m, space.voxel_size_m(), group_count, b);
  const Candidates& candidates = b.candidates;
  const std::vector<std::uint32_t>& group = b.group;

  const double v = space.voxel_size_m();
  const auto centre = [v](std::uint64_t code) { return kernels::voxel_code_centre(code, v); };

  // The contacts' order first (descending mass; equal masses by their smallest Morton code, which
  // makes the order total), so that only the first max_contacts are built: a frame of a million
  // isolated voxels must not make a million contacts. The masses are summed in candidate order, as
  // the contacts' below, so they are the same numbers.
  auto& mass = b.group_mass;
  auto& first_code = b.first_code;
  mass.assign(group_count, 0.0), first_code.assign(group_count, kernels::kNoMortonCode);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    mass[group[i]] += candidates.likelihood[i];
    first_code[group[i]] = std::min(first_code[group[i]], candidates.codes[i]);
  }
  auto& order = b.order;
  order.resize(group_count);
  std::iota(order.begin(), order.end(), 0u);
  const std::size_t kept = std::min(group_count, config.max_contacts);
  // The order is total, so sorting only the first `kept` gives them as a full sort would.
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(kept), order.end(),
                    [&](std::uint32_t l, std::uint32_t r) {
                      return mass[l] != mass[r] ? mass[l] > mass[r] : first_code[l] < first_code[r];
                    });
  b.dropped = group_count - kept;
  constexpr std::uint32_t kDropped = std::numeric_limits<std::uint32_t>::max();
  auto& rank = b.rank;
  rank.assign(group_count, kDropped);
  for (std::size_t r = 0; r < kept; ++r) rank[order[r]] = static_cast<std::uint32_t>(r);

  // Reductions in candidate order. Σ H·c / Σ H, then a second pass for the spread about that position.
  std::vector<Contact> contacts(kept);
  auto& source_mask = b.source_mask;
  auto& force_sum = b.force_sum;
  auto& force_weight = b.force_weight;
  auto& force_count = b.force_count;
  auto& force_plain = b.force_plain;
  source_mask.assign(kept, 0);
  force_sum.assign(kept, Eigen::Vector3d::Zero()), force_plain.assign(kept, Eigen::Vector3d::Zero());
  force_weight.assign(kept, 0.0), force_count.assign(kept, 0);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const std::uint32_t g = rank[group[i]];
    if (g == kDropped) continue;
    const double h = candidates.likelihood[i];
    Contact& k = contacts[g];
    k.position_m += h * centre(candidates.codes[i]);
    k.likelihood = std::max(k.likelihood, h);
    ++k.voxels;
    source_mask[g] |= candidates.sources[i];
    Eigen::Vector3d f;
    if (kernels::voxel_force(columns, candidates.slots[i], f)) {
      force_sum[g] += h * f;
      force_weight[g] += h;
      force_plain[g] += f;
      ++force_count[g];
    }
  }
  // τ > 0, so every group has mass > 0 (summed above, in this same candidate order).
  for (std::size_t r = 0; r < kept; ++r) {
    contacts[r].mass = mass[order[r]];
    contacts[r].position_m /= contacts[r].mass;
  }
  auto& spread = b.spread;
  spread.assign(kept, 0.0);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const std::uint32_t g = rank[group[i]];
    if (g == kDropped) continue;
    spread[g] += candidates.likelihood[i] * (centre(candidates.codes[i]) - contacts[g].position_m).squaredNorm();
  }
  const auto& names = space.source_names();
  for (std::size_t g = 0; g < kept; ++g) {
    Contact& k = contacts[g];
    k.sigma_m = std::sqrt(spread[g] / k.mass);
    for (std::size_t s = 0; s < names.size(); ++s)
      if (source_mask[g] & (std::uint64_t{1} << s)) k.sources.push_back(names[s]);
    std::sort(k.sources.begin(), k.sources.end());
    if (force_count[g] > 0) {
      k.has_force = true;
      k.force_n = force_weight[g] > 0.0 ? Eigen::Vector3d(force_sum[g] / force_weight[g])
                                        : Eigen::Vector3d(force_plain[g] / force_count[g]);
    }
  }
  return contacts;  // in rank order: descending mass
}

}  // namespace contactfuse
