// contactfuse — the data that crosses the public API: hypothesis clouds in, contacts and frames out.
//
//   HypothesisType   regular / support / null (seed §4.2.1)
//   HypothesisCloud  one generator's output at one time, structure-of-arrays
//   HypothesisCloudView  the same over memory the caller owns (a .cfl chunk, numpy or C arrays)
//   Contact, Frame   what condensation returns (seed §4.6.2)
//   errors           contactfuse/core/errors.hpp (InputError and the rest), included here
//
// Thread-safety: plain values; share them read-only or copy them.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "contactfuse/core/errors.hpp"

namespace contactfuse {

/// How the integrator treats a hypothesis (seed §4.2.1, "Contact hypotheses types").
enum class HypothesisType : std::uint8_t {
  kRegular = 0,  ///< perceptual evidence from a real sensor
  kSupport = 1,  ///< context or prediction: raises fused likelihood, never a contact on its own
  kNull = 2,  ///< a place where no contact can be: vetoes whatever it fuses with
};

/// "regular", "support", "null".
[[nodiscard]] const char* to_string(HypothesisType type);
/// Parses "regular" / "support" / "null"; returns false for anything else.
[[nodiscard]] bool parse_hypothesis_type(const std::string& text, HypothesisType& out);

/// A cloud of contact hypotheses from one source at one time, as structure-of-arrays: element i of
/// x_m, y_m, z_m, likelihood (and fx_n, fy_n, fz_n when present) is hypothesis i.
struct HypothesisCloud {
  std::string source;  ///< generator id, e.g. "force_torque"
  HypothesisType type = HypothesisType::kRegular;
  double t_s = 0.0;  ///< log time of the cloud [s]
  std::vector<double> x_m, y_m, z_m;  ///< positions in the hypothesis-space frame [m]
  std::vector<double> likelihood;  ///< p(c | x, g) in [0, 1]
  std::vector<double> fx_n, fy_n, fz_n;  ///< optional force vectors [N]: all empty or all size()
  /// When true, every earlier entry of this source is removed before the cloud is added, so the
  /// source's newest cloud is its whole belief (fusion rule 7; right for single-contact sources, Eq. 4.1).
  bool replace = false;

  std::size_t size() const { return x_m.size(); }
  bool has_force() const { return !fx_n.empty(); }
  void reserve(std::size_t n);
  void push_back(double x, double y, double z, double p);
  void push_back(double x, double y, double z, double p, double fx, double fy, double fz);
};

/// A hypothesis cloud whose arrays belong to someone else: the spans of a .cfl log's chunk as read, a
/// caller's numpy or C arrays. What the integrator takes; nothing is copied before fusion. It holds
/// pointers only: valid while the memory it views is, and a HypothesisCloud converts to it implicitly.
struct HypothesisCloudView {
  std::string_view source;
  HypothesisType type = HypothesisType::kRegular;
  double t_s = 0.0;  ///< [s]
  std::span<const double> x_m, y_m, z_m, likelihood;  ///< [m], [m], [m], in [0, 1]
  std::span<const double> fx_n, fy_n, fz_n;  ///< [N]: all empty or all size()
  bool replace = false;

  HypothesisCloudView() = default;
  HypothesisCloudView(const HypothesisCloud& c)  // NOLINT(google-explicit-constructor): a cloud is a view
      : source(c.source), type(c.type), t_s(c.t_s), x_m(c.x_m), y_m(c.y_m), z_m(c.z_m), likelihood(c.likelihood),
        fx_n(c.fx_n), fy_n(c.fy_n), fz_n(c.fz_n), replace(c.replace) {}

  std::size_t size() const { return x_m.size(); }
  bool has_force() const { return !fx_n.empty(); }
};

/// One condensed contact (seed §4.6.2): a likelihood-weighted summary of a set of voxels.
struct Contact {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< Σ H·c / Σ H over voxel centres c
  double sigma_m = 0.0;  ///< sqrt(Σ H·|c − position|² / Σ H)
  double mass = 0.0;  ///< Σ H
  double likelihood = 0.0;  ///< max H
  std::size_t voxels = 0;  ///< number of voxels condensed into this contact
  std::vector<std::string> sources;  ///< sorted union of the sources of the voxels' live entries
  bool has_force = false;  ///< true when any of the voxels' live entries carried a force
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();  ///< likelihood-weighted mean force [N]
  std::int64_t id = -1;  ///< track id while it persists (ContactTracker); −1 when not tracked
};

/// What happened to a tracked contact in a frame (core/contact_tracker.hpp).
enum class ContactEventType : std::uint8_t {
  kStarted = 0,  ///< a contact with no track near it: a new id
  kMoved = 1,  ///< a track's position moved beyond the move threshold since its last event
  kEnded = 2,  ///< a track unmatched for end_after frames: its id is not used again
};
/// "started", "moved", "ended".
[[nodiscard]] const char* to_string(ContactEventType type);

struct ContactEvent {
  ContactEventType event = ContactEventType::kStarted;
  std::int64_t id = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< the contact's (for ended: the last) position
  double likelihood = 0.0;
  std::vector<std::string> sources;
};

/// The integrator's answer at one time: contacts sorted by descending mass, and, when contacts are
/// tracked, the frame's events (started and moved in contact order, then ended by id).
struct Frame {
  double t_s = 0.0;
  std::vector<Contact> contacts;  ///< descending mass, at most CondensationConfig::max_contacts
  std::vector<ContactEvent> events;
  std::size_t contacts_dropped = 0;  ///< contacts past max_contacts, the least massive, left out
};

}  // namespace contactfuse
