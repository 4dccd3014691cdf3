#include "contactfuse/sim/experiment_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "util/text_format.hpp"

namespace contactfuse {

void MetricsConfig::validate() const {
  const auto positive = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0.0))
      throw InputError(std::string("metrics: ") + name + " must be finite and > 0, got " + format_number(v));
  };
  positive(match_radius_m, "match_radius_m");
  positive(any_frame_radius_m, "any_frame_radius_m");
  if (!(std::isfinite(started_force_n) && started_force_n >= 0.0))
    throw InputError("metrics: started_force_n must be finite and >= 0, got " + format_number(started_force_n));
}

bool TouchScore::detected() const {
  std::size_t at_end = 0, matched = 0;
  for (const ContactScore& c : contacts) at_end += c.in_last_frame, matched += c.in_last_frame && c.matched;
  return at_end > 0 && matched == at_end;
}

std::size_t TouchScore::contacts_at_end() const {
  std::size_t n = 0;
  for (const ContactScore& c : contacts) n += c.in_last_frame;
  return n;
}

std::vector<std::pair<std::size_t, std::size_t>> match_one_to_one(const std::vector<Eigen::Vector3d>& truth,
                                                                  const std::vector<Eigen::Vector3d>& reported,
                                                                  double radius_m) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < truth.size(); ++i)
    for (std::size_t j = 0; j < reported.size(); ++j) {
      const double d = (truth[i] - reported[j]).norm();
      if (d <= radius_m) pairs.emplace_back(d, i, j);
    }
  std::sort(pairs.begin(), pairs.end());  // nearest first; ties by truth index, then reported index
  std::vector<bool> truth_used(truth.size(), false), reported_used(reported.size(), false);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const auto& [d, i, j] : pairs) {
    if (truth_used[i] || reported_used[j]) continue;
    truth_used[i] = reported_used[j] = true;
    out.emplace_back(i, j);
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

std::vector<Eigen::Vector3d> positions(const FrameTruth& t) {
  std::vector<Eigen::Vector3d> out;
  for (const TruthContact& c : t.contacts) out.push_back(c.position_m);
  return out;
}

std::vector<Eigen::Vector3d> positions(const Frame& f) {
  std::vector<Eigen::Vector3d> out;
  for (const Contact& c : f.contacts) out.push_back(c.position_m);
  return out;
}

/// The loose measure of one frame: for each true contact the nearest reported one, whatever the distance.
void score_any_frame(const FrameTruth& t, const Frame& frame, double radius_m, std::map<int, ContactScore>& by_id,
                     std::map<std::int64_t, bool>& track_near, std::size_t& untracked_false) {
  std::vector<bool> near(frame.contacts.size(), false);
  for (const TruthContact& truth : t.contacts) {
    ContactScore& s = by_id[truth.id];
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < frame.contacts.size(); ++c) {
      const double d = (frame.contacts[c].position_m - truth.position_m).norm();
      if (d <= radius_m) near[c] = true;
      best = std::min(best, d);
    }
    s.nearest_m = std::min(s.nearest_m, best);
    if (best <= radius_m) ++s.frames_detected_any, s.epsilon_any_frame_m += best;
  }
  for (std::size_t c = 0; c < frame.contacts.size(); ++c) {
    const std::int64_t id = frame.contacts[c].id;
    if (id < 0)
      untracked_false += near[c] ? 0 : 1;
    else
      track_near[id] = track_near[id] || near[c];
  }
}

}  // namespace

TouchScore score_touch(const std::vector<FrameTruth>& truth, const std::vector<Frame>& frames,
                       const MetricsConfig& config) {
  config.validate();
  TouchScore out;
  std::map<int, ContactScore> by_id;
  std::map<double, const Frame*> frame_at;
  for (const Frame& f : frames) frame_at[f.t_s] = &f;
  const Frame empty;
  std::map<std::int64_t, bool> track_near;  // the loose count: track id → came near a true contact
  std::size_t untracked_false = 0;
  std::optional<double> started_at;  // the first frame with a true contact at started_force_n
  for (const FrameTruth& t : truth) {
    for (const TruthContact& c : t.contacts) {
      by_id[c.id].id = c.id;
      ++by_id[c.id].frames_in_contact;
      if (!started_at && c.force_n >= config.started_force_n) started_at = t.t_s;
    }
  }
  out.started = started_at.has_value();
  double latest = -std::numeric_limits<double>::infinity();
  for (const FrameTruth& t : truth) latest = std::max(latest, t.t_s);
  for (const FrameTruth& t : truth) {
    const auto it = frame_at.find(t.t_s);
    const Frame& frame = it == frame_at.end() ? empty : *it->second;
    for (const auto& [i, j] : match_one_to_one(positions(t), positions(frame), config.match_radius_m)) {
      ContactScore& s = by_id[t.contacts[i].id];
      ++s.frames_matched;
      if (t.t_s == latest) {
        s.matched = true;
        s.epsilon_m = (t.contacts[i].position_m - frame.contacts[j].position_m).norm();
        s.sigma_m = frame.contacts[j].sigma_m;
      }
    }
    if (t.t_s == latest) {
      for (const TruthContact& c : t.contacts) by_id[c.id].in_last_frame = true;
      std::size_t matched = 0;
      for (const TruthContact& c : t.contacts) matched += by_id[c.id].matched;
      out.false_contacts = frame.contacts.size() - matched;
    }
    if (it != frame_at.end()) score_any_frame(t, frame, config.any_frame_radius_m, by_id, track_near, untracked_false);
  }
  // Frames with no truth at their time: every tracked contact there is only ever far from truth.
  std::map<double, const FrameTruth*> truth_at;
  for (const FrameTruth& t : truth) truth_at[t.t_s] = &t;
  for (const Frame& f : frames) {
    const auto it = truth_at.find(f.t_s);
    if (it == truth_at.end())
      score_any_frame(FrameTruth{f.t_s, {}}, f, config.any_frame_radius_m, by_id, track_near, untracked_false);
  }
  // Latency: the first `started` event near a true contact of its frame, in time order.
  if (started_at) {
    for (const auto& [t_s, frame] : frame_at) {
      const auto tt = truth_at.find(t_s);
      if (tt == truth_at.end() || out.latency_s) continue;
      for (const ContactEvent& e : frame->events) {
        if (e.event != ContactEventType::kStarted) continue;
        bool near = false;
        for (const TruthContact& c : tt->second->contacts)
          near = near || (c.position_m - e.position_m).norm() <= config.match_radius_m;
        if (near) {
          out.latency_s = t_s - *started_at;
          break;
        }
      }
    }
  }
  for (auto& [id, s] : by_id) {
    s.detected_any_frame = s.frames_detected_any > 0;
    if (s.detected_any_frame) s.epsilon_any_frame_m /= static_cast<double>(s.frames_detected_any);
    out.contacts.push_back(s);
  }
  out.false_tracks_any_frame = untracked_false;
  for (const auto& [id, was_near] : track_near) out.false_tracks_any_frame += was_near ? 0 : 1;
  return out;
}

std::vector<TableRow> summarize(const std::vector<TouchScore>& scores, const std::vector<std::string>& configurations) {
  std::vector<TableRow> rows;
  for (const std::string& name : configurations) {
    TableRow row;
    row.configuration = name;
    double epsilon = 0.0, sigma = 0.0, epsilon_any = 0.0, latency = 0.0;
    std::size_t frames_in_contact = 0, frames_matched = 0;
    for (const TouchScore& touch : scores) {
      if (touch.configuration != name) continue;
      row.false_contacts += touch.false_contacts;
      if (touch.contacts_at_end() > 0) ++row.touches_total, row.touches_detected += touch.detected();
      if (touch.latency_s) ++row.latency_touches, latency += *touch.latency_s;
      for (const ContactScore& c : touch.contacts) {
        frames_in_contact += c.frames_in_contact, frames_matched += c.frames_matched;
        if (!c.in_last_frame) continue;
        ++row.total;
        if (c.detected_any_frame) ++row.detected_any_frame, epsilon_any += c.epsilon_any_frame_m;
        if (!c.matched) continue;
        ++row.detected;
        epsilon += c.epsilon_m, sigma += c.sigma_m;
      }
    }
    if (row.total > 0) row.detection_rate = static_cast<double>(row.detected) / static_cast<double>(row.total);
    if (row.detected > 0) {
      row.epsilon_cm = 100.0 * epsilon / static_cast<double>(row.detected);
      row.sigma_cm = 100.0 * sigma / static_cast<double>(row.detected);
    }
    if (row.detected_any_frame > 0)
      row.epsilon_any_frame_cm = 100.0 * epsilon_any / static_cast<double>(row.detected_any_frame);
    if (frames_in_contact > 0)
      row.persistence = static_cast<double>(frames_matched) / static_cast<double>(frames_in_contact);
    if (row.latency_touches > 0) row.latency_s = latency / static_cast<double>(row.latency_touches);
    rows.push_back(row);
  }
  return rows;
}

std::vector<TouchScore> touches_with(const std::vector<TouchScore>& scores, bool multi) {
  std::vector<TouchScore> out;
  for (const TouchScore& t : scores)
    if ((t.contacts_at_end() > 1) == multi) out.push_back(t);
  return out;
}

}  // namespace contactfuse
