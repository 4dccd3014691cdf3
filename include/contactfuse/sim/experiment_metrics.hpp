// contactfuse — the measures of the seed's validation experiment (§4.7.1, Table 4.1, Fig. 4.15), on the
// frames one configuration produced for one touch and that touch's ground truth.
//
//   TouchScore s = score_touch(truth, frames, MetricsConfig{});   per true contact and per touch
//   std::vector<TableRow> rows = summarize(scores, {"Tactile", "Force", …});
//
// The headline measures are strict, scored at the frame a user acts on: the last frame of the touch
// (the hold), where the hand still presses and a grasp controller would read the contacts.
//   match     — the true contacts of that frame and the reported contacts of the frame at the same t are
//               paired one to one, nearest pair first (greedy by distance; ties: the true contact, then
//               the reported contact listed first), only pairs within match_radius_m (2 cm). A reported
//               contact serves at most one true contact.
//   detected  — a true contact of the last frame that is matched; a touch is detected when every true
//               contact of its last frame is (the seed's denominator is touches: 43).
//   ε, σ      — over matched contacts: the distance to the matched contact, and its sigma (the seed:
//               "the distance between the ground truth contact and the result of the contact condensation";
//               "the standard deviation of the centroid calculation").
//   false     — reported contacts of the last frame matched to no true contact.
//   persistence — per true contact, the share of the frames in which it exists (the push and the hold)
//               where it is matched one to one in that frame.
//   latency   — per touch, from the first frame where a true contact's force reaches started_force_n to
//               the first `started` event (ContactTracker) within match_radius_m of a true contact of its
//               frame; undefined when there is no such event.
// The earlier, loose measures stay beside them for comparison, and are never the headline: a true contact
// counted as detected when the nearest contact of *any* frame came within any_frame_radius_m (10 cm), its
// ε the mean over those frames. They flattered: one contact served two true ones, a contact seen once
// and lost at the hold counted, and a generator 5 cm off "detected".
// Thread-safety: pure functions.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "contactfuse/core/types.hpp"

namespace contactfuse {

struct MetricsConfig {
  /// One-to-one matches within this distance [m]. 2 cm: under the finger spacing of the shipped hand
  /// (two pads are 5 cm apart), four integrator voxels, and what a grasp correction can use.
  double match_radius_m = 0.02;
  /// The loose measure's radius [m] (any frame, not one-to-one); kept only for comparison.
  double any_frame_radius_m = 0.10;
  /// A true contact has started when its force reaches this [N] (latency's clock starts there).
  double started_force_n = 0.1;
  void validate() const;
  friend bool operator==(const MetricsConfig&, const MetricsConfig&) = default;
};

/// One true contact of one frame.
struct TruthContact {
  int id = 0;  ///< stable within the touch
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< on the object surface
  double force_n = 0.0;  ///< magnitude of the contact force
};

/// The true contacts of one frame.
struct FrameTruth {
  double t_s = 0.0;
  std::vector<TruthContact> contacts;
};

struct ContactScore {
  int id = 0;
  bool in_last_frame = false;  ///< the contact exists at the touch's last frame (counted in the table)
  bool matched = false;  ///< matched one to one within the radius at the last frame
  double epsilon_m = 0.0;  ///< at the last frame, when matched (0 otherwise)
  double sigma_m = 0.0;
  std::size_t frames_in_contact = 0, frames_matched = 0;  ///< persistence = matched / in contact
  // The loose measure (any frame, 10 cm, not one-to-one), for comparison only.
  bool detected_any_frame = false;
  std::size_t frames_detected_any = 0;
  double epsilon_any_frame_m = 0.0;  ///< mean over frames_detected_any
  double nearest_m = std::numeric_limits<double>::infinity();  ///< min distance over its frames
};

struct TouchScore {
  std::string configuration, object;
  int touch = 0;
  std::string style;  ///< the approach style (touch_planner.hpp), set by the experiment
  std::vector<ContactScore> contacts;  ///< by id
  std::size_t false_contacts = 0;  ///< unmatched reported contacts at the last frame
  std::size_t false_tracks_any_frame = 0;  ///< the loose count: tracks never within the loose radius
  std::optional<double> latency_s;  ///< see the top of this header
  bool started = false;  ///< some true contact reached started_force_n
  /// Every true contact of the last frame matched (false when the last frame has none).
  [[nodiscard]] bool detected() const;
  [[nodiscard]] std::size_t contacts_at_end() const;
};

/// Frames are matched to truth by time (a frame without truth at its t has no true contact; the last
/// truth frame without a frame at its t has no reported contact). Frames should carry events
/// (IntegratorConfig::tracking) for the latency; untracked frames give none.
[[nodiscard]] TouchScore score_touch(const std::vector<FrameTruth>& truth, const std::vector<Frame>& frames,
                                     const MetricsConfig& config = {});

/// One-to-one pairs (truth index, reported index) within radius_m, nearest first (see the top).
[[nodiscard]] std::vector<std::pair<std::size_t, std::size_t>> match_one_to_one(
    const std::vector<Eigen::Vector3d>& truth, const std::vector<Eigen::Vector3d>& reported, double radius_m);

/// One row of Table 4.1: the strict measures, then the touches, persistence, latency and the loose measure.
struct TableRow {
  std::string configuration;
  std::size_t detected = 0, total = 0;  ///< true contacts of last frames: matched / all
  double detection_rate = 0.0;  ///< detected / total
  double epsilon_cm = 0.0, sigma_cm = 0.0;  ///< means over the matched contacts
  std::size_t false_contacts = 0;  ///< unmatched reported contacts at last frames
  std::size_t touches_detected = 0, touches_total = 0;  ///< touches with true contacts at the end
  double persistence = 0.0;  ///< pooled: matched frames / frames in contact
  std::optional<double> latency_s;  ///< mean over touches with a latency
  std::size_t latency_touches = 0;  ///< how many touches that mean is over
  std::size_t detected_any_frame = 0;  ///< the loose measure over the same true contacts
  double epsilon_any_frame_cm = 0.0;
};

/// Rows in the order of `configurations` (scores of other configurations are ignored).
[[nodiscard]] std::vector<TableRow> summarize(const std::vector<TouchScore>& scores,
                                              const std::vector<std::string>& configurations);
/// The scores of touches with exactly one true contact at the end (`multi` false) or with more (`multi`
/// true): a single-contact generator (force-torque, range) can explain only one of simultaneous contacts.
[[nodiscard]] std::vector<TouchScore> touches_with(const std::vector<TouchScore>& scores, bool multi);

}  // namespace contactfuse
