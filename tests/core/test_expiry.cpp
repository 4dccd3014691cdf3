// Expiry through the per-source time queues (src/core/expiry_queue) and the fused value the space
// keeps per slot, against a literal reference (std::map, every entry scanned), on random operations:
// clouds whose times go backwards as well as forwards, replacing clouds, nulls, detaches, expiry at
// arbitrary times, and enough dead slots to compact. Run with one and two threads.
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include <limits>

#include "contactfuse/core/condensation.hpp"
#include "contactfuse/core/hypothesis_space.hpp"
#include "core/expiry_queue.hpp"
#include "grid/hash_index.hpp"
#include "test_util.hpp"

namespace contactfuse {
namespace {

using Key = std::tuple<int, int, int>;
struct RefEntry {
  double p, t;
  HypothesisType type;
};
using RefSpace = std::map<Key, std::map<int, RefEntry>>;  // voxel → source index → entry

constexpr double kVoxel = 0.01;
const std::vector<std::string> kSources{"a", "b", "c"};

void ref_expire(RefSpace& ref, double now, double timeout) {
  for (auto it = ref.begin(); it != ref.end();) {
    std::erase_if(it->second, [&](const auto& e) { return now - e.second.t > timeout; });
    it = it->second.empty() ? ref.erase(it) : std::next(it);
  }
}
void ref_remove_source(RefSpace& ref, int s) {
  for (auto it = ref.begin(); it != ref.end();) {
    it->second.erase(s);
    it = it->second.empty() ? ref.erase(it) : std::next(it);
  }
}

/// One point per voxel, so a voxel's entry is the point's likelihood (no merging to model).
void ref_add(RefSpace& ref, int s, const std::vector<Key>& keys, const std::vector<double>& p, double t,
             HypothesisType type) {
  for (std::size_t i = 0; i < keys.size(); ++i) {
    auto& entries = ref[keys[i]];
    entries[s] = {p[i], t, type};
    bool others_null = false;
    for (const auto& [o, e] : entries) others_null |= o != s && e.type == HypothesisType::kNull;
    if (type == HypothesisType::kNull) {
      std::erase_if(entries, [&](const auto& e) { return e.first != s; });
    } else if (others_null) {
      entries.erase(s);
      if (entries.empty()) ref.erase(keys[i]);
    }
  }
}

Eigen::Vector3d centre(const Key& k) {
  return {kVoxel * (std::get<0>(k) + 0.5), kVoxel * (std::get<1>(k) + 0.5), kVoxel * (std::get<2>(k) + 0.5)};
}

void expect_same(const HypothesisSpace& space, const RefSpace& ref, int step) {
  std::size_t entries = 0, candidates = 0;
  for (const auto& [key, es] : ref) entries += es.size();
  ASSERT_EQ(space.voxel_count(), ref.size()) << "step " << step;
  ASSERT_EQ(space.entry_count(), entries) << "step " << step;
  for (const auto& [key, es] : ref) {
    const auto v = space.voxel_at(centre(key));
    ASSERT_TRUE(v) << "step " << step;
    ASSERT_EQ(v->entries.size(), es.size()) << "step " << step;
    auto it = es.begin();
    for (const auto& e : v->entries) {
      EXPECT_EQ(e.source, kSources[static_cast<std::size_t>(it->first)]);
      EXPECT_EQ(e.t_s, it->second.t);
      ++it;
    }
    candidates += v->candidate;
  }
  // The fused value kept per slot (what condensation thresholds) is the one fused from the columns,
  // bit for bit: one threshold contact per candidate voxel, with exactly its H.
  CondensationConfig config;
  config.method = CondensationMethod::kThreshold;
  config.threshold = 1e-9;
  config.max_contacts = std::numeric_limits<std::size_t>::max();  // every candidate voxel, however many
  const auto contacts = condense(space, config);
  const auto key_of = [](const Eigen::Vector3d& p) {  // a contact's position is H·c / H: c up to rounding
    return Key{static_cast<int>(std::lround(p.x() / kVoxel - 0.5)), static_cast<int>(std::lround(p.y() / kVoxel - 0.5)),
               static_cast<int>(std::lround(p.z() / kVoxel - 0.5))};
  };
  std::map<Key, double> fused;
  for (const auto& v : space.voxels())
    if (v.candidate && v.fused_likelihood >= 1e-9) fused[key_of(v.centre_m)] = v.fused_likelihood;
  ASSERT_EQ(contacts.size(), fused.size()) << "step " << step;
  for (const auto& k : contacts) {
    const auto it = fused.find(key_of(k.position_m));
    ASSERT_NE(it, fused.end()) << "step " << step;
    EXPECT_EQ(k.likelihood, it->second) << "step " << step;
  }
  EXPECT_LE(fused.size(), candidates);
}

void run_random_operations(int threads, std::uint64_t seed) {
  test::in_arena(threads, [&] {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    HypothesisSpace space(kVoxel);
    space.register_sources(kSources);  // source s of the reference is source s of the space
    RefSpace ref;
    const double timeout = 0.25;
    double t = 0.0;
    for (int step = 0; step < test::sized(400, 120); ++step) {
      const double op = u(rng);
      // Mostly forward in time, sometimes back: the queues must then fall back to a scan.
      t += u(rng) < 0.15 ? -0.3 * u(rng) : 0.08 * u(rng);
      const int s = static_cast<int>(rng() % kSources.size());
      if (op < 0.1) {
        space.expire(t, timeout);
        ref_expire(ref, t, timeout);
      } else if (op < 0.13) {
        space.remove_source_entries(kSources[static_cast<std::size_t>(s)]);
        ref_remove_source(ref, s);
      } else {
        // Distinct voxels in a 24³ box, so expiry leaves thousands of dead slots to compact.
        const std::size_t n = 1 + rng() % 600;
        std::map<Key, double> chosen;
        while (chosen.size() < n)
          chosen[{static_cast<int>(rng() % 24), static_cast<int>(rng() % 24), static_cast<int>(rng() % 24)}] = u(rng);
        const double type_draw = u(rng);
        const HypothesisType type = type_draw < 0.7    ? HypothesisType::kRegular
                                    : type_draw < 0.85 ? HypothesisType::kSupport
                                                       : HypothesisType::kNull;
        HypothesisCloud c;
        c.source = kSources[static_cast<std::size_t>(s)];
        c.t_s = t;
        c.type = type;
        c.replace = u(rng) < 0.1;
        std::vector<Key> keys;
        std::vector<double> p;
        for (const auto& [key, likelihood] : chosen) {
          const Eigen::Vector3d x = centre(key);
          c.push_back(x.x(), x.y(), x.z(), likelihood);
          keys.push_back(key), p.push_back(likelihood);
        }
        space.add_cloud(c, HypothesisSpace::Expiry{t, timeout});
        ref_expire(ref, t, timeout);
        if (c.replace) ref_remove_source(ref, s);
        ref_add(ref, s, keys, p, t, type);
      }
      expect_same(space, ref, step);
      if (::testing::Test::HasFatalFailure()) return;
    }
  });
}

TEST(Expiry, QueuedExpiryMatchesAFullScanForAnyTimeOrder) {
  for (const std::uint64_t seed : {1u, 2u}) {
    SCOPED_TRACE(seed);
    run_random_operations(1, seed);
    run_random_operations(2, seed);
  }
}

TEST(ExpiryQueue, PopsOnlyExpiredBatchesAndRemapsAfterCompaction) {
  ExpiryQueue q;
  const std::vector<std::uint32_t> first{3, 1}, second{2}, third{0, 3};
  q.reserve_push(5);
  q.push(1.0, first), q.push(2.0, second), q.push(2.0, third);
  EXPECT_EQ(q.pending(), 5u);
  std::vector<std::uint32_t> seen;
  q.pop_expired(2.5, 1.0, [&](std::uint32_t s) { seen.push_back(s); });
  EXPECT_EQ(seen, first) << "only the batch older than now - timeout";
  EXPECT_EQ(q.pending(), 3u);
  // Slot 2 dropped by compaction, 0 → 0, 3 → 1.
  const std::vector<std::uint32_t> old_to_new{0, kernels::kNoSlot, kernels::kNoSlot, 1};
  q.remap(old_to_new);
  seen.clear();
  q.pop_expired(10.0, 1.0, [&](std::uint32_t s) { seen.push_back(s); });
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(q.pending(), 0u);
  EXPECT_TRUE(q.ordered());
  q.reserve_push(2);
  q.push(5.0, second);
  q.push(4.0, first);  // older than the newest batch
  EXPECT_FALSE(q.ordered());
  EXPECT_EQ(q.pending(), 0u);
  const std::vector<std::uint8_t> flags{1, 0, 1};
  const std::vector<double> times{3.0, 9.0, 1.0};
  q.rebuild(flags, times);
  EXPECT_TRUE(q.ordered());
  seen.clear();
  q.pop_expired(100.0, 1.0, [&](std::uint32_t s) { seen.push_back(s); });
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{2, 0})) << "present entries only, oldest first";
}

TEST(ExpiryQueue, DropStaleKeepsOnlyTheItemsThatNameTheirEntry) {
  ExpiryQueue q;
  const std::vector<std::uint32_t> a{0, 1, 2}, b{1}, c{2, 3};
  q.reserve_push(6);
  q.push(1.0, a), q.push(2.0, b), q.push(3.0, c);
  // Slot 0 gone, 1 rewritten at t = 2, 2 rewritten at t = 3, 3 written at t = 3.
  const std::vector<std::uint8_t> flags{0, 1, 1, 1};
  const std::vector<double> times{1.0, 2.0, 3.0, 3.0};
  q.drop_stale(flags, times);
  EXPECT_EQ(q.pending(), 3u);
  std::vector<std::uint32_t> seen;
  q.pop_expired(2.5, 0.0, [&](std::uint32_t s) { seen.push_back(s); });
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{1})) << "the batch at t = 1 is empty now; t = 2 keeps slot 1";
  seen.clear();
  q.pop_expired(9.0, 0.0, [&](std::uint32_t s) { seen.push_back(s); });
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{2, 3}));
}

TEST(Expiry, ASourceRewritingItsVoxelsStillExpiresAfterItsStaleSlotsAreDropped) {
  // The same 1 000 voxels from one source, 200 clouds, nothing expires: its queue passes twice the
  // slots every other cloud and drops its stale slots; every entry must still expire when its newest
  // write is old enough, and not before.
  HypothesisSpace space(kVoxel);
  HypothesisCloud c;
  c.source = "a";
  for (int i = 0; i < 1000; ++i) {  // a 10³ block of voxels, x fastest
    const int x = i % 10, y = i / 10 % 10, z = i / 100;
    c.push_back(kVoxel * (x + 0.5), kVoxel * (y + 0.5), kVoxel * (z + 0.5), 0.5);
  }
  for (int k = 0; k < 200; ++k) {
    c.t_s = k;
    space.add_cloud(c, HypothesisSpace::Expiry{c.t_s, 1e9});
  }
  EXPECT_EQ(space.entry_count(), 1000u);
  space.expire(198.0 + 1e9 + 0.5, 1e9);
  EXPECT_EQ(space.entry_count(), 1000u) << "written at t = 199: not yet";
  space.expire(199.0 + 1e9 + 1.0, 1e9);
  EXPECT_EQ(space.entry_count(), 0u) << "every entry still expires once its newest write is old enough";
}

TEST(ExpiryQueue, CloudsAtOneTimeDoNotPileUpInTheQueue) {
  // Time stands still (allowed: equal times) and one source resends the same slots: the batch at that
  // time collects a copy per cloud; dropping stale slots must also drop the repeats.
  ExpiryQueue q;
  const std::vector<std::uint32_t> slots{4, 2, 0};
  const std::vector<std::uint8_t> flags{1, 0, 1, 0, 1};
  const std::vector<double> times(5, 7.0);
  for (int k = 0; k < 100; ++k) {
    q.reserve_push(slots.size());
    q.push(7.0, slots);
  }
  EXPECT_EQ(q.pending(), 300u);
  q.drop_stale(flags, times);
  EXPECT_EQ(q.pending(), 3u);
  std::vector<std::uint32_t> seen;
  q.pop_expired(9.0, 1.0, [&](std::uint32_t s) { seen.push_back(s); });
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{0, 2, 4}));
}

}  // namespace
}  // namespace contactfuse
