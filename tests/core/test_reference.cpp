// The integrator against a deliberately simple reference (std::map, serial, rules read literally) on
// random logs, and the integrator against itself with one and two threads.
#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <random>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include "contactfuse/core/integrator.hpp"
#include "test_util.hpp"

namespace contactfuse {
namespace {

using Key = std::tuple<long, long, long>;

struct RefEntry {
  double p, t;
  HypothesisType type;
  bool has_force;
  Eigen::Vector3d f;
};

struct ReferenceIntegrator {
  double v, timeout;
  CondensationConfig condensation;
  std::map<Key, std::map<std::string, RefEntry>> space;
  std::set<std::string> active, delivered;

  void expire(double now) {  // rule 5
    for (auto it = space.begin(); it != space.end();) {
      std::erase_if(it->second, [&](const auto& e) { return now - e.second.t > timeout; });
      it = it->second.empty() ? space.erase(it) : std::next(it);
    }
  }

  void remove_source(const std::string& name) {  // rules 6 and 7
    for (auto it = space.begin(); it != space.end();) {
      it->second.erase(name);
      it = it->second.empty() ? space.erase(it) : std::next(it);
    }
  }

  void detach(const std::string& name) {
    active.erase(name), delivered.erase(name);
    remove_source(name);
  }

  std::optional<Frame> add(const HypothesisCloud& c) {
    expire(c.t_s);
    if (c.replace) remove_source(c.source);
    std::map<Key, std::vector<std::size_t>> groups;  // in point order
    for (std::size_t i = 0; i < c.size(); ++i)
      groups[{std::lround(std::floor(c.x_m[i] / v)), std::lround(std::floor(c.y_m[i] / v)),
              std::lround(std::floor(c.z_m[i] / v))}]
          .push_back(i);
    for (const auto& [key, members] : groups) {
      double sum = 0;
      Eigen::Vector3d wf = Eigen::Vector3d::Zero();
      for (const auto i : members) {
        sum += c.likelihood[i];
        if (c.has_force()) wf += c.likelihood[i] * Eigen::Vector3d(c.fx_n[i], c.fy_n[i], c.fz_n[i]);
      }
      auto& entries = space[key];
      entries[c.source] = {std::min(1.0, sum), c.t_s, c.type, c.has_force(), sum > 0 ? Eigen::Vector3d(wf / sum) : wf};
      const auto others_null = std::any_of(entries.begin(), entries.end(), [&](const auto& e) {
        return e.first != c.source && e.second.type == HypothesisType::kNull;
      });
      if (c.type == HypothesisType::kNull) {  // rule 4: null deletes every other entry
        std::erase_if(entries, [&](const auto& e) { return e.first != c.source; });
      } else if (others_null) {  // ... and nothing is stored where another source's null is
        entries.erase(c.source);
        if (entries.empty()) space.erase(key);
      }
    }
    active.insert(c.source);
    delivered.insert(c.source);
    if (!std::includes(delivered.begin(), delivered.end(), active.begin(), active.end())) return std::nullopt;
    delivered.clear();
    return frame(c.t_s);
  }

  Frame frame(double now) {
    expire(now);
    struct Cand {
      Key key;
      double h;
      std::set<std::string> sources;
      bool has_force = false;
      Eigen::Vector3d f = Eigen::Vector3d::Zero();
    };
    std::map<Key, Cand> cands;
    for (const auto& [key, entries] : space) {
      double complement = 1;
      bool regular = false, null = false;
      Cand c{key, 0, {}};
      double fw = 0;
      Eigen::Vector3d fs = Eigen::Vector3d::Zero();
      for (const auto& [name, e] : entries) {
        complement *= 1 - e.p;
        regular |= e.type == HypothesisType::kRegular;
        null |= e.type == HypothesisType::kNull;
        c.sources.insert(name);
        if (e.has_force) c.has_force = true, fw += e.p, fs += e.p * e.f;
      }
      c.h = 1 - complement;
      c.f = fw > 0 ? Eigen::Vector3d(fs / fw) : fs;
      if (regular && !null && c.h >= condensation.effective_threshold() - 1e-12) cands.emplace(key, c);
    }
    std::vector<std::vector<Key>> groups;
    if (condensation.method == CondensationMethod::kThreshold) {
      for (const auto& [key, c] : cands) groups.push_back({key});
    } else if (condensation.method == CondensationMethod::kCentroid) {
      if (!cands.empty()) groups.emplace_back();
      for (const auto& [key, c] : cands) groups.back().push_back(key);
    } else {
      std::set<Key> seen;
      for (const auto& [start, c] : cands) {
        if (!seen.insert(start).second) continue;
        groups.push_back({start});
        std::queue<Key> q;
        q.push(start);
        while (!q.empty()) {
          const auto [x, y, z] = q.front();
          q.pop();
          for (long dx = -1; dx <= 1; ++dx)
            for (long dy = -1; dy <= 1; ++dy)
              for (long dz = -1; dz <= 1; ++dz) {
                const Key n{x + dx, y + dy, z + dz};
                if (cands.count(n) && seen.insert(n).second) groups.back().push_back(n), q.push(n);
              }
        }
      }
    }
    Frame out;
    out.t_s = now;
    for (const auto& g : groups) {
      Contact k;
      double fw = 0;
      Eigen::Vector3d fs = Eigen::Vector3d::Zero();
      std::set<std::string> sources;
      const auto centre = [&](const Key& key) {
        return Eigen::Vector3d((static_cast<double>(std::get<0>(key)) + 0.5) * v,
                               (static_cast<double>(std::get<1>(key)) + 0.5) * v,
                               (static_cast<double>(std::get<2>(key)) + 0.5) * v);
      };
      for (const Key& key : g) {
        const Cand& c = cands.at(key);
        k.mass += c.h;
        k.position_m += c.h * centre(key);
        k.likelihood = std::max(k.likelihood, c.h);
        sources.insert(c.sources.begin(), c.sources.end());
        if (c.has_force) k.has_force = true, fw += c.h, fs += c.h * c.f;
      }
      k.position_m /= k.mass;
      double spread = 0;
      for (const Key& key : g) spread += cands.at(key).h * (centre(key) - k.position_m).squaredNorm();
      k.sigma_m = std::sqrt(spread / k.mass);
      k.voxels = g.size();
      k.sources.assign(sources.begin(), sources.end());
      k.force_n = fs / fw;
      out.contacts.push_back(k);
    }
    return out;
  }
};

struct LogStep {
  bool detach = false;
  HypothesisCloud cloud;
};

std::vector<LogStep> random_log(std::uint64_t seed, int steps, int max_points, double spread = 0.3) {
  std::mt19937_64 rng(seed);
  const std::vector<std::pair<std::string, HypothesisType>> sources{{"tactile", HypothesisType::kRegular},
                                                                    {"ft", HypothesisType::kRegular},
                                                                    {"sim", HypothesisType::kSupport},
                                                                    {"free", HypothesisType::kNull}};
  std::uniform_real_distribution<double> u(0, 1), pos(-0.05, 0.05);
  std::vector<LogStep> log;
  double t = 0;
  for (int s = 0; s < steps; ++s) {
    t += u(rng) * 0.1;
    LogStep step;
    const auto& [name, usual_type] = sources[rng() % sources.size()];
    // Now and then a source sends another type, so that its own entries of one type replace another.
    const HypothesisType type = u(rng) < 0.1 ? static_cast<HypothesisType>(rng() % 3) : usual_type;
    step.cloud.source = name, step.cloud.type = type, step.cloud.t_s = t;
    step.cloud.replace = u(rng) < 0.2;
    step.detach = u(rng) < 0.05;
    if (!step.detach) {
      const int n = static_cast<int>(rng() % static_cast<std::uint64_t>(max_points));
      const bool force = u(rng) < 0.5;
      const Eigen::Vector3d centre(pos(rng), pos(rng), pos(rng));
      for (int i = 0; i < n; ++i) {
        const double p = type == HypothesisType::kNull ? 0.5 * u(rng) : u(rng) * 0.6;
        const Eigen::Vector3d q = centre + spread * Eigen::Vector3d(pos(rng), pos(rng), pos(rng));
        if (force) {
          step.cloud.push_back(q.x(), q.y(), q.z(), p, 10 * pos(rng), 10 * pos(rng), 10 * pos(rng));
        } else {
          step.cloud.push_back(q.x(), q.y(), q.z(), p);
        }
      }
    }
    log.push_back(std::move(step));
  }
  return log;
}

/// Contacts in a canonical order (by position rounded to a nanometre, since the two sides' weighted
/// means may differ in the last bit) so that equal-mass ties cannot reorder the comparison.
std::vector<Contact> canonical(std::vector<Contact> contacts) {
  const auto key = [](const Contact& c) {
    return std::make_tuple(std::llround(c.position_m.x() * 1e9), std::llround(c.position_m.y() * 1e9),
                           std::llround(c.position_m.z() * 1e9));
  };
  std::sort(contacts.begin(), contacts.end(), [&](const Contact& a, const Contact& b) { return key(a) < key(b); });
  return contacts;
}

void expect_same_frames(const Frame& got, const Frame& want, const std::string& where) {
  ASSERT_EQ(got.t_s, want.t_s) << where;
  for (std::size_t i = 1; i < got.contacts.size(); ++i)
    EXPECT_GE(got.contacts[i - 1].mass, got.contacts[i].mass) << where << ": not sorted by mass";
  ASSERT_EQ(got.contacts.size(), want.contacts.size()) << where;
  const auto g = canonical(got.contacts), w = canonical(want.contacts);
  for (std::size_t i = 0; i < g.size(); ++i) {
    EXPECT_TRUE(g[i].position_m.isApprox(w[i].position_m, 1e-9)) << where << " contact " << i;
    EXPECT_NEAR(g[i].mass, w[i].mass, 1e-9) << where;
    EXPECT_NEAR(g[i].sigma_m, w[i].sigma_m, 1e-9) << where;
    EXPECT_NEAR(g[i].likelihood, w[i].likelihood, 1e-12) << where;
    EXPECT_EQ(g[i].voxels, w[i].voxels) << where;
    EXPECT_EQ(g[i].sources, w[i].sources) << where;
    ASSERT_EQ(g[i].has_force, w[i].has_force) << where;
    if (g[i].has_force) {
      EXPECT_LT((g[i].force_n - w[i].force_n).norm(), 1e-9 * (1 + w[i].force_n.norm())) << where;
    }
  }
}

class AgainstReference : public ::testing::TestWithParam<CondensationMethod> {};

TEST_P(AgainstReference, RandomLogsGiveTheSameFrames) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    IntegratorConfig config;
    config.voxel_size_m = seed % 2 ? 0.005 : 0.01;
    config.timeout_s = 0.3;
    config.condensation.method = GetParam();
    config.threads = 2;
    Integrator integrator(config);
    ReferenceIntegrator reference{config.voxel_size_m, config.timeout_s, config.condensation, {}, {}, {}};
    std::size_t frames = 0;
    for (const LogStep& step : random_log(seed, 120, 400)) {
      if (step.detach) {
        bool accepted = true;
        try {
          integrator.detach(step.cloud.source, step.cloud.t_s);
        } catch (const InputError&) {
          accepted = false;
        }
        EXPECT_EQ(accepted, reference.active.count(step.cloud.source) == 1);
        if (accepted) reference.detach(step.cloud.source);
        continue;
      }
      const auto got = integrator.add_cloud(step.cloud);
      const auto want = reference.add(step.cloud);
      ASSERT_EQ(got.has_value(), want.has_value()) << "seed " << seed << " t " << step.cloud.t_s;
      if (got) {
        expect_same_frames(*got, *want, "seed " + std::to_string(seed) + " frame " + std::to_string(frames));
        ++frames;
      }
    }
    EXPECT_GT(frames, 10u) << "seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, AgainstReference,
                         ::testing::Values(CondensationMethod::kCluster, CondensationMethod::kCentroid,
                                           CondensationMethod::kThreshold),
                         [](const ::testing::TestParamInfo<CondensationMethod>& p) {
                           return std::string(to_string(p.param));
                         });

bool bitwise_equal(const Frame& a, const Frame& b) {
  if (a.t_s != b.t_s || a.contacts.size() != b.contacts.size()) return false;
  for (std::size_t i = 0; i < a.contacts.size(); ++i) {
    const Contact &x = a.contacts[i], &y = b.contacts[i];
    if (x.position_m != y.position_m || x.sigma_m != y.sigma_m || x.mass != y.mass || x.likelihood != y.likelihood ||
        x.voxels != y.voxels || x.sources != y.sources || x.has_force != y.has_force || x.force_n != y.force_n)
      return false;
  }
  return true;
}

TEST(ThreadCount, LargeCloudsGiveBitIdenticalFramesWithOneAndTwoThreads) {
  // Clouds large enough that every parallel stage runs in parallel (above the serial cutoffs).
  const auto log = random_log(77, test::sized(40, 16), 60000, 3.0);  // ±15 cm around each centre: many clusters
  for (const auto method :
       {CondensationMethod::kCluster, CondensationMethod::kCentroid, CondensationMethod::kThreshold}) {
    IntegratorConfig config;
    config.condensation.method = method;
    config.condensation.threshold = 0.05;
    config.threads = 1;
    Integrator one(config);
    config.threads = 2;
    Integrator two(config);
    std::size_t frames = 0, contacts = 0;
    for (const LogStep& step : log) {
      if (step.detach) continue;
      const auto a = one.add_cloud(step.cloud);
      const auto b = two.add_cloud(step.cloud);
      ASSERT_EQ(a.has_value(), b.has_value());
      if (!a) continue;
      ASSERT_TRUE(bitwise_equal(*a, *b)) << to_string(method) << " frame " << frames;
      ++frames;
      contacts += a->contacts.size();
    }
    EXPECT_GE(frames, static_cast<std::size_t>(test::sized(6, 4)));
    if (method != CondensationMethod::kCentroid) {
      EXPECT_GT(contacts, 10 * frames) << "must cover many contacts";
    }
  }
}

}  // namespace
}  // namespace contactfuse
