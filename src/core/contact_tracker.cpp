#include "contactfuse/core/contact_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "util/text_format.hpp"

namespace contactfuse {

void TrackingConfig::validate() const {
  if (!(std::isfinite(track_radius_m) && track_radius_m >= 0.0))
    throw InputError("tracking: track_radius_m must be finite and >= 0, got " + format_number(track_radius_m));
  if (end_after_frames < 1)
    throw InputError("tracking: end_after_frames must be >= 1, got " + std::to_string(end_after_frames));
  if (!(std::isfinite(move_threshold_m) && move_threshold_m >= 0.0))
    throw InputError("tracking: move_threshold_m must be finite and >= 0, got " + format_number(move_threshold_m));
}

ContactTracker::ContactTracker(const TrackingConfig& config) : config_(config) { config_.validate(); }

void ContactTracker::update(Frame& frame) {
  std::vector<Contact>& contacts = frame.contacts;
  frame.events.clear();
  // Every pair within the radius, nearest first; ties by track id, then contact index.
  struct Pair {
    double distance;
    std::size_t track, contact;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < tracks_.size(); ++t)
    for (std::size_t c = 0; c < contacts.size(); ++c) {
      const double d = (contacts[c].position_m - tracks_[t].position_m).norm();
      if (d <= config_.track_radius_m) pairs.push_back({d, t, c});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return std::tie(a.distance, a.track, a.contact) < std::tie(b.distance, b.track, b.contact);
  });
  std::vector<std::size_t> track_of(contacts.size(), tracks_.size());  // tracks_.size(): none
  std::vector<bool> track_used(tracks_.size(), false);
  for (const Pair& p : pairs) {
    if (track_used[p.track] || track_of[p.contact] != tracks_.size()) continue;
    track_used[p.track] = true;
    track_of[p.contact] = p.track;
  }

  const auto event = [&](ContactEventType type, const Track& t) {
    frame.events.push_back(
        {type, t.id, type == ContactEventType::kEnded ? t.position_m : t.reported_m, t.likelihood, t.sources});
  };
  std::vector<Track> fresh;
  for (std::size_t c = 0; c < contacts.size(); ++c) {  // in contact (mass) order
    Contact& contact = contacts[c];
    if (track_of[c] == tracks_.size()) {
      fresh.push_back({next_id_++, contact.position_m, contact.position_m, contact.likelihood, contact.sources, 0});
      contact.id = fresh.back().id;
      event(ContactEventType::kStarted, fresh.back());
      continue;
    }
    Track& t = tracks_[track_of[c]];
    contact.id = t.id;
    t.position_m = contact.position_m, t.likelihood = contact.likelihood, t.sources = contact.sources, t.missed = 0;
    if ((contact.position_m - t.reported_m).norm() > config_.move_threshold_m) {
      t.reported_m = contact.position_m;
      event(ContactEventType::kMoved, t);
    }
  }
  std::vector<Track> kept;
  kept.reserve(tracks_.size() + fresh.size());
  for (std::size_t t = 0; t < tracks_.size(); ++t) {  // ascending id
    if (!track_used[t] && ++tracks_[t].missed >= config_.end_after_frames) {
      event(ContactEventType::kEnded, tracks_[t]);
      continue;
    }
    kept.push_back(std::move(tracks_[t]));
  }
  for (Track& t : fresh) kept.push_back(std::move(t));  // new ids are the largest: order stays ascending
  tracks_.swap(kept);
}

}  // namespace contactfuse
