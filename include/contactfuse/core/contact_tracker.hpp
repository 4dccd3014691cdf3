// contactfuse — contacts tracked across frames: ids that persist, and started / moved / ended events,
// which is what a controller consumes (a contact event, in the seed's title).
//
//   ContactTracker tracker(TrackingConfig{});   radius 2 cm, end after 1 frame, moved beyond 5 mm
//   tracker.update(frame);                      sets each contact's id, fills frame.events
//
// Matching: every (track, contact) pair within track_radius_m, nearest pair first (ties: lower track
// id, then earlier contact), each track and contact used once (greedy). A matched contact takes the
// track's id; if it is farther than move_threshold_m from where the track last reported (started or
// moved), a moved event. An unmatched contact starts a new track (ids 1, 2, …, never reused). A track
// unmatched for end_after_frames frames in a row ends; until then it still matches.
// Deterministic: the result depends only on the frames, never on threads or timing. There is no
// velocity model: two contacts that meet head-on closer than either moved in a frame may swap ids.
//
// Thread-safety: one thread at a time per tracker.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "contactfuse/core/types.hpp"

namespace contactfuse {

struct TrackingConfig {
  bool enabled = false;  ///< Integrator: track contacts and emit events (`--events`)
  double track_radius_m = 0.02;  ///< a contact continues a track this close [m] (`--track-radius`)
  int end_after_frames = 1;  ///< a track ends after this many frames without a contact (`--end-after`)
  double move_threshold_m = 0.005;  ///< moved: farther than this from the last reported position [m]

  /// Throws InputError naming the first bad field: radius and threshold finite and ≥ 0, end_after ≥ 1.
  void validate() const;
  friend bool operator==(const TrackingConfig&, const TrackingConfig&) = default;
};

class ContactTracker {
 public:
  explicit ContactTracker(const TrackingConfig& config = {});

  /// Assigns frame.contacts[i].id and replaces frame.events with this frame's events.
  void update(Frame& frame);

  std::size_t active_tracks() const { return tracks_.size(); }
  const TrackingConfig& config() const { return config_; }

 private:
  struct Track {
    std::int64_t id;
    Eigen::Vector3d position_m;  ///< where its contact is now (matching)
    Eigen::Vector3d reported_m;  ///< where its last started / moved event put it
    double likelihood;
    std::vector<std::string> sources;
    int missed;  ///< frames in a row without a contact
  };
  TrackingConfig config_;
  std::vector<Track> tracks_;  // ascending id
  std::int64_t next_id_ = 1;
};

}  // namespace contactfuse
