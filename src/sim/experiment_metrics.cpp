#include "contactfuse/sim/experiment_metrics.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "util/text_format.hpp"

namespace contactfuse {

void MetricsConfig::validate() const {
  if (!(std::isfinite(detect_radius_m) && detect_radius_m > 0.0))
    throw InputError("metrics: detect_radius_m must be finite and > 0, got " + format_number(detect_radius_m));
}

TouchScore score_touch(const std::vector<FrameTruth>& truth, const std::vector<Frame>& frames, const MetricsConfig& config) {
  config.validate();
  TouchScore out;
  std::map<int, ContactScore> by_id;
  std::map<std::int64_t, bool> track_near;  // track id → came near a true contact
  std::size_t untracked_false = 0;
  std::map<double, const FrameTruth*> truth_at;
  for (const FrameTruth& f : truth) {
    truth_at[f.t_s] = &f;
    for (const auto& [id, p] : f.contacts) by_id[id].id = id;
  }
  for (const Frame& frame : frames) {
    const auto it = truth_at.find(frame.t_s);
    const FrameTruth* t = it == truth_at.end() ? nullptr : it->second;
    std::vector<bool> near(frame.contacts.size(), false);
    if (t) {
      for (const auto& [id, p] : t->contacts) {
        ContactScore& s = by_id[id];
        ++s.frames_in_contact;
        double best = std::numeric_limits<double>::infinity();
        std::size_t nearest = 0;
        for (std::size_t c = 0; c < frame.contacts.size(); ++c) {
          const double d = (frame.contacts[c].position_m - p).norm();
          if (d <= config.detect_radius_m) near[c] = true;
          if (d < best) best = d, nearest = c;
        }
        s.nearest_m = std::min(s.nearest_m, best);
        if (best <= config.detect_radius_m) {
          ++s.frames_detected;
          s.epsilon_m += best;
          s.sigma_m += frame.contacts[nearest].sigma_m;
        }
      }
    }
    for (std::size_t c = 0; c < frame.contacts.size(); ++c) {
      const std::int64_t id = frame.contacts[c].id;
      if (id < 0) {
        untracked_false += near[c] ? 0 : 1;
      } else {
        track_near[id] = track_near[id] || near[c];
      }
    }
  }
  for (auto& [id, s] : by_id) {
    s.detected = s.frames_detected > 0;
    if (s.detected) s.epsilon_m /= static_cast<double>(s.frames_detected), s.sigma_m /= static_cast<double>(s.frames_detected);
    out.contacts.push_back(s);
  }
  out.false_contacts = untracked_false;
  for (const auto& [id, was_near] : track_near) out.false_contacts += was_near ? 0 : 1;
  return out;
}

std::pair<std::size_t, std::size_t> detected_within(const std::vector<TouchScore>& scores, const std::string& configuration,
                                                    double radius_m) {
  std::size_t within = 0, total = 0;
  for (const TouchScore& t : scores) {
    if (t.configuration != configuration) continue;
    for (const ContactScore& c : t.contacts) total += 1, within += c.nearest_m <= radius_m ? 1 : 0;
  }
  return {within, total};
}

std::vector<TableRow> summarize(const std::vector<TouchScore>& scores, const std::vector<std::string>& configurations) {
  std::vector<TableRow> rows;
  for (const std::string& name : configurations) {
    TableRow row;
    row.configuration = name;
    double epsilon = 0.0, sigma = 0.0;
    for (const TouchScore& touch : scores) {
      if (touch.configuration != name) continue;
      row.false_contacts += touch.false_contacts;
      for (const ContactScore& c : touch.contacts) {
        ++row.total;
        if (!c.detected) continue;
        ++row.detected;
        epsilon += c.epsilon_m, sigma += c.sigma_m;
      }
    }
    if (row.total > 0) row.detection_rate = static_cast<double>(row.detected) / static_cast<double>(row.total);
    if (row.detected > 0) {
      row.epsilon_cm = 100.0 * epsilon / static_cast<double>(row.detected);
      row.sigma_cm = 100.0 * sigma / static_cast<double>(row.detected);
    }
    rows.push_back(row);
  }
  return rows;
}

std::vector<TouchScore> touches_with(const std::vector<TouchScore>& scores, bool multi) {
  std::vector<TouchScore> out;
  for (const TouchScore& t : scores)
    if ((t.contacts.size() > 1) == multi) out.push_back(t);
  return out;
}

}  // namespace contactfuse
