// contactfuse — the measures of the seed's validation experiment (§4.7.1, Table 4.1, Fig. 4.15), on the
// frames one configuration produced for one touch and that touch's ground truth.
//
//   TouchScore s = score_touch(truth, frames, MetricsConfig{});   per true contact: detected, ε, σ
//   std::vector<TableRow> rows = summarize(scores, {"Tactile", "Force", …});
//
// Definitions (the seed: "the distance between the ground truth contact and the result of the contact
// condensation is used as the error measure ε; the standard deviation of the centroid calculation …
// as the precision measure σ"), made exact per true contact j over the frames k in which it exists:
//   e_jk  = distance from the true point to the nearest detected contact of frame k;
//   detected_j  ⇔  e_jk ≤ detect_radius_m in at least one frame;
//   ε_j = mean e_jk over those frames, σ_j = mean sigma of the nearest contact over the same frames.
// A detected contact (a track id of the frames) is false when it never comes within detect_radius_m of
// a true contact of its frame. The table's ε and σ are means over the detected true contacts.
// Thread-safety: pure functions.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "contactfuse/core/types.hpp"

namespace contactfuse {

struct MetricsConfig {
  /// A true contact counts as detected within this distance [m]. 10 cm compares like with like: the
  /// seed's Force row has ε = 5.37 cm, so its detections were not limited to a few centimetres.
  double detect_radius_m = 0.10;
  void validate() const;
  friend bool operator==(const MetricsConfig&, const MetricsConfig&) = default;
};

/// The true contacts of one frame: (id within the touch, point on the object surface [m]).
struct FrameTruth {
  double t_s = 0.0;
  std::vector<std::pair<int, Eigen::Vector3d>> contacts;
};

struct ContactScore {
  int id = 0;
  bool detected = false;
  std::size_t frames_in_contact = 0, frames_detected = 0;
  double epsilon_m = 0.0;  ///< mean over frames_detected (0 when not detected)
  double sigma_m = 0.0;
  double nearest_m = std::numeric_limits<double>::infinity();  ///< min e_jk over its frames, any distance
};

struct TouchScore {
  std::string configuration, object;
  int touch = 0;
  std::string style;                   ///< the approach style (touch_planner.hpp), set by the experiment
  std::vector<ContactScore> contacts;  ///< by id
  std::size_t false_contacts = 0;      ///< tracked contacts never near a true one
};

/// Frames are matched to truth by time (a frame without truth at its t has no true contact). Frames
/// must carry track ids (IntegratorConfig::tracking) for false contacts to be counted per track;
/// untracked contacts (id −1) count one each.
[[nodiscard]] TouchScore score_touch(const std::vector<FrameTruth>& truth, const std::vector<Frame>& frames,
                                     const MetricsConfig& config = {});

/// One row of Table 4.1.
struct TableRow {
  std::string configuration;
  std::size_t detected = 0, total = 0;
  double detection_rate = 0.0;                   ///< detected / total
  double epsilon_cm = 0.0, sigma_cm = 0.0;       ///< means over the detected true contacts
  std::size_t false_contacts = 0;
};

/// True contacts of `configuration` whose nearest detection ever came within radius_m (a tighter
/// criterion than the table's, for the "near every touch" goal): {within, total}.
[[nodiscard]] std::pair<std::size_t, std::size_t> detected_within(const std::vector<TouchScore>& scores,
                                                                  const std::string& configuration, double radius_m);

/// Rows in the order of `configurations` (scores of other configurations are ignored).
[[nodiscard]] std::vector<TableRow> summarize(const std::vector<TouchScore>& scores,
                                              const std::vector<std::string>& configurations);
/// The scores of touches with exactly one true contact (`multi` false) or with more (`multi` true):
/// a single-contact generator (force-torque, range) can explain only one of simultaneous contacts.
[[nodiscard]] std::vector<TouchScore> touches_with(const std::vector<TouchScore>& scores, bool multi);

}  // namespace contactfuse
