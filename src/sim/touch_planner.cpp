#include "contactfuse/sim/touch_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

#include "contactfuse/sim/inverse_kinematics.hpp"
#include "contactfuse/sim/noise.hpp"
#include "util/text_format.hpp"

namespace contactfuse {
namespace {

/// The i-th point of the van der Corput sequence in `base`, in [0, 1).
double radical_inverse(std::uint64_t i, std::uint64_t base) {
  double f = 1.0, r = 0.0;
  for (; i > 0; i /= base) f /= static_cast<double>(base), r += f * static_cast<double>(i % base);
  return r;
}

SphereCloud transformed(const SphereCloud& in_palm, const Eigen::Isometry3d& palm) {
  SphereCloud out = in_palm;
  for (std::size_t j = 0; j < out.size(); ++j) {
    const Eigen::Vector3d c = palm * Eigen::Vector3d(in_palm.cx[j], in_palm.cy[j], in_palm.cz[j]);
    out.cx[j] = c.x(), out.cy[j] = c.y(), out.cz[j] = c.z();
  }
  return out;
}

Scene object_scene(const std::string& name, const TriangleMesh& mesh, const Eigen::Isometry3d& pose) {
  Scene s;
  s.add_mesh(name, mesh, pose);
  s.commit();
  return s;
}

/// A hand posture, its spheres in the palm frame (they move rigidly with the palm during a touch) and
/// the point of the palm frame that is put on the aim line.
struct Approach {
  ApproachStyle style;
  JointValues posture;
  SphereCloud hand_in_palm;
  Eigen::Vector3d lead_in_palm = Eigen::Vector3d::Zero();
};

Approach approach_of(const RobotModel& robot, const SensorModel& sensors, int palm,
                     const std::vector<std::string>& hand, ApproachStyle style) {
  Approach a;
  a.style = style;
  for (const RobotJoint& j : robot.joints())
    if (j.type != JointType::kFixed) a.posture[j.name] = 0.0;
  // Curled fingers bend away from the lead: fingers 2 and 3 for a fingertip touch (finger 1 straight
  // ahead, as camera_push), finger 3 alone for pads (it flexes toward palm −x, away from d).
  const std::vector<const char*> curled =
      style == ApproachStyle::kFingertip
          ? std::vector<const char*>{"finger_2_proximal_joint", "finger_3_proximal_joint"}
          : std::vector<const char*>{"finger_3_proximal_joint"};
  for (const char* joint : curled)
    if (a.posture.count(joint)) a.posture[joint] = 1.2;
  const LinkPoses rest = robot.forward_kinematics(a.posture);
  const Eigen::Isometry3d to_palm = rest.at(static_cast<std::size_t>(palm)).inverse();
  robot.spheres_in_root(rest, hand, a.hand_in_palm);
  a.hand_in_palm = transformed(a.hand_in_palm, to_palm);
  if (style == ApproachStyle::kPads) {
    // The lead: the midpoint of the pads that face palm +x, which is put along d.
    int facing = 0;
    for (const TactilePad& pad : sensors.pads) {
      const Eigen::Isometry3d in_palm = to_palm * rest.at(static_cast<std::size_t>(pad.link)) * pad.origin;
      if (in_palm.linear().col(2).x() < 0.9) continue;
      a.lead_in_palm += in_palm.translation(), ++facing;
    }
    if (facing == 0)
      throw ModelError("touch plan: no tactile pad faces palm +x with the fingers straight (pads style)");
    a.lead_in_palm /= facing;
  }
  if (style == ApproachStyle::kPalm) {
    // The lead: the middle of the palm's +y side face, from the palm's own spheres.
    double side = -1e9, z_low = 1e9, z_high = -1e9;
    for (std::size_t i = 0; i < a.hand_in_palm.size(); ++i) {
      if (a.hand_in_palm.link[i] != palm) continue;
      side = std::max(side, a.hand_in_palm.cy[i] + a.hand_in_palm.r[i]);
      z_low = std::min(z_low, a.hand_in_palm.cz[i] - a.hand_in_palm.r[i]);
      z_high = std::max(z_high, a.hand_in_palm.cz[i] + a.hand_in_palm.r[i]);
    }
    if (side < -1e8) throw ModelError("touch plan: palm_link has no spheres (palm style)");
    a.lead_in_palm = Eigen::Vector3d(0.0, side, (z_low + z_high) / 2);
  }
  return a;
}

/// The palm's orientation for approach direction d (unit; for pads, the direction the pads face).
/// Fingertip: palm z along d, palm x horizontal across it. Pads: palm x along d's horizontal part, palm
/// z horizontal across it, so the straight fingers lie level with their pads facing that way (pads
/// facing a d tilted down would meet a vertical wall on the finger's rounded side, 3–4 mm behind the
/// pad plane, where no taxel is pressed). The palm is on the side nearer the robot's x axis. Palm:
/// palm y along d, palm z horizontal across it (the fingers point sideways, level), the arm behind.
Eigen::Matrix3d palm_rotation(ApproachStyle style, const Eigen::Vector3d& d) {
  Eigen::Matrix3d r;
  const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(d).normalized();  // horizontal, left of d
  if (style == ApproachStyle::kPalm) {
    r.col(1) = d, r.col(2) = d.y() >= 0 ? -across : across;
    r.col(0) = r.col(1).cross(r.col(2));
    return r;
  }
  if (style == ApproachStyle::kFingertip) {
    r.col(0) = across, r.col(2) = d;
  } else {
    r.col(0) = Eigen::Vector3d(d.x(), d.y(), 0.0).normalized(), r.col(2) = d.y() >= 0 ? -across : across;
  }
  r.col(1) = r.col(2).cross(r.col(0));
  return r;
}

/// The object's outward surface normal where the line aim − back·d + s·d first meets it, from three
/// rays 2 mm apart (a plane through their hits); zero when one of them misses.
Eigen::Vector3d surface_normal_ahead(const Scene& scene, const Eigen::Vector3d& aim, const Eigen::Vector3d& d,
                                     double back) {
  const Eigen::Vector3d u = Eigen::Vector3d::UnitZ().cross(d).normalized(), v = d.cross(u);
  const Eigen::Vector3d origins[3] = {aim - back * d, aim - back * d + 0.002 * u, aim - back * d + 0.002 * v};
  std::vector<double> ox, oy, oz, dx(3, d.x()), dy(3, d.y()), dz(3, d.z());
  for (const Eigen::Vector3d& o : origins) ox.push_back(o.x()), oy.push_back(o.y()), oz.push_back(o.z());
  RayHits hits;
  scene.cast_rays({ox, oy, oz, dx, dy, dz, 2 * back}, hits);
  for (const double t : hits.t)
    if (!std::isfinite(t)) return Eigen::Vector3d::Zero();
  const auto hit = [&](std::size_t i) { return Eigen::Vector3d(origins[i] + hits.t[i] * d); };
  Eigen::Vector3d n = (hit(1) - hit(0)).cross(hit(2) - hit(0));
  if (!(n.norm() > 1e-12)) return Eigen::Vector3d::Zero();
  n.normalize();
  return n.dot(d) > 0 ? Eigen::Vector3d(-n) : n;  // outward: against the approach
}

/// Whether a contact lies on a tactile pad's area, within 5 mm of its plane (the pad's skin is flat,
/// the finger under it rounded).
bool on_a_pad(const SensorModel& sensors, const LinkPoses& poses, const TrueContact& c) {
  for (const TactilePad& pad : sensors.pads) {
    if (pad.link != c.link) continue;
    const Eigen::Vector3d q = (poses[static_cast<std::size_t>(pad.link)] * pad.origin).inverse() * c.position_m;
    if (std::abs(q.x()) <= pad.rows * pad.pitch_m / 2 && std::abs(q.y()) <= pad.cols * pad.pitch_m / 2 &&
        std::abs(q.z()) <= 0.005)
      return true;
  }
  return false;
}

}  // namespace

const char* approach_style_name(ApproachStyle style) {
  switch (style) {
    case ApproachStyle::kPads: return "pads";
    case ApproachStyle::kPalm: return "palm";
    case ApproachStyle::kFingertip: break;
  }
  return "fingertip";
}

void TouchPlanConfig::validate() const {
  const auto fail = [](const std::string& what) { throw InputError("touch plan: " + what); };
  if (!object_xy_m.allFinite()) fail("object_xy_m must be finite");
  if (!(tick_s > 0 && std::isfinite(tick_s))) fail("tick_s must be finite and > 0");
  if (contact_tick < 1 || ticks <= contact_tick + push_ticks)
    fail("need 1 <= contact_tick and contact_tick + push_ticks < ticks");
  if (push_ticks < 0) fail("push_ticks must be >= 0");
  for (const auto& [name, v] : {std::pair{"standoff_step_m", standoff_step_m},
                                {"push_per_tick_m", push_per_tick_m},
                                {"contact_compliance_m", contact_compliance_m},
                                {"contact_stiffness_n_per_m", contact_stiffness_n_per_m},
                                {"friction_coefficient", friction_coefficient},
                                {"fixed_push_m", fixed_push_m}})
    if (!(std::isfinite(v) && v >= 0)) fail(std::string(name) + " must be finite and >= 0");
  if (!(max_azimuth_rad >= 0 && max_azimuth_rad <= 3.0)) fail("max_azimuth_rad must lie in [0, 3]");
  if (!(max_elevation_rad >= 0 && max_elevation_rad <= 1.5)) fail("max_elevation_rad must lie in [0, 1.5]");
  if (!(aim_height_min >= 0 && aim_height_min <= aim_height_max && aim_height_max <= 1))
    fail("need 0 <= aim_height_min <= aim_height_max <= 1");
  if (styles.empty()) fail("styles must name at least one approach style");
}

namespace {

/// What every candidate touch of one object shares.
struct PlanContext {
  const RobotModel& robot;
  const SensorModel& sensors;
  const std::string& object;
  const TriangleMesh& mesh;
  const TouchPlanConfig& config;
  int palm;
  std::vector<std::string> chain;  // the arm's joints up to the palm
  IkConfig ik;
  std::set<int> hand_links;
};

/// The contact forces on the robot: normal by the contact's stiffness, and Coulomb friction against
/// the hand's last sliding direction relative to the object, in each contact's plane.
std::vector<Eigen::Vector3d> contact_forces(const std::vector<TrueContact>& contacts, const Eigen::Vector3d& sliding,
                                            const TouchPlanConfig& config) {
  std::vector<Eigen::Vector3d> forces;
  for (const TrueContact& c : contacts) {
    const double normal_n = config.contact_stiffness_n_per_m * c.depth_m;
    const Eigen::Vector3d tangential = sliding - sliding.dot(c.normal) * c.normal;  // in the contact plane
    Eigen::Vector3d force = normal_n * c.normal;
    if (tangential.norm() > 1e-9) force -= config.friction_coefficient * normal_n * tangential.normalized();
    forces.push_back(force);
  }
  return forces;
}

/// Whether tick k of a touch is one the plan may keep: nothing but the base near the table, only the
/// hand touching, no contact before the contact tick and one at it, made by the style's part.
bool tick_usable(const PlanContext& c, const Approach& approach, int k, const SphereCloud& all, const LinkPoses& poses,
                 const std::vector<TrueContact>& contacts) {
  for (std::size_t j = 0; j < all.size(); ++j)
    if (!(all.cz[j] - all.r[j] > 0.002 || all.link[j] == 0)) return false;
  for (const TrueContact& contact : contacts)
    if (!c.hand_links.count(contact.link)) return false;  // the arm touched: not a hand touch
  if (k < c.config.contact_tick && !contacts.empty()) return false;  // touched early (a second part)
  if (k != c.config.contact_tick) return true;
  if (contacts.empty()) return false;  // IK error kept it off
  if (approach.style == ApproachStyle::kPads)  // a pad touch meets with pads only
    return std::all_of(contacts.begin(), contacts.end(),
                       [&](const TrueContact& contact) { return on_a_pad(c.sensors, poses, contact); });
  if (approach.style == ApproachStyle::kPalm)  // a palm touch meets with the palm
    return std::any_of(contacts.begin(), contacts.end(),
                       [&](const TrueContact& contact) { return contact.link == c.palm; });
  return true;
}

/// One candidate: the hand from `back` before the aim point along d, in the approach's posture, to first
/// contact, the push and the hold, the object sliding under it (or fixed); nothing when the hand passes
/// the object, IK fails, or a tick is not usable (tick_usable), or no contact is left at the hold.
std::optional<SimulatedTouch> try_touch(const PlanContext& c, const Approach& approach,
                                        const Eigen::Isometry3d& object_pose, const Scene& at_rest,
                                        const Eigen::Vector3d& aim, const Eigen::Vector3d& d, int index) {
  const TouchPlanConfig& config = c.config;
  const double back = 0.40;
  // Pads face the surface they will meet: against its normal's horizontal part where it has one.
  Eigen::Vector3d facing = d;
  if (approach.style == ApproachStyle::kPads) {
    const Eigen::Vector3d n = surface_normal_ahead(at_rest, aim, d, back);
    if (std::hypot(n.x(), n.y()) > 0.5) facing = -n;
  }
  const Eigen::Matrix3d rotation = palm_rotation(approach.style, facing);
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  start.linear() = rotation;
  start.translation() = aim - back * d - rotation * approach.lead_in_palm;
  const double travel = travel_to_contact(transformed(approach.hand_in_palm, start), at_rest, d, 2 * back);
  if (!std::isfinite(travel)) return std::nullopt;  // the hand passes the object
  SimulatedTouch touch;
  touch.object = c.object, touch.index = index, touch.direction = d, touch.style = approach.style;
  JointValues q = approach.posture;
  double last_advance = 0.0, last_slide = 0.0;
  Eigen::Vector3d sliding = d;  // the hand's last motion relative to the object (friction opposes it)
  for (int k = 0; k < config.ticks; ++k) {
    const int after = std::clamp(k - config.contact_tick, 0, config.push_ticks);
    double advance =
        k < config.contact_tick ? -config.standoff_step_m * (config.contact_tick - k) : config.push_per_tick_m * after;
    if (config.object_fixed) advance = std::min(advance, config.fixed_push_m);
    const double slide = config.object_fixed ? 0.0 : std::max(0.0, advance - config.contact_compliance_m);
    const Eigen::Vector3d relative =
        (advance - last_advance) * d - (slide - last_slide) * Eigen::Vector3d(d.x(), d.y(), 0.0);
    if (relative.norm() > 1e-9) sliding = relative.normalized();  // still (the hold): stuck, as it last slid
    last_advance = advance, last_slide = slide;
    Eigen::Isometry3d pose = object_pose;
    pose.translation() += slide * Eigen::Vector3d(d.x(), d.y(), 0.0);
    Eigen::Isometry3d palm_target = start;
    palm_target.translation() += (travel + advance) * d;
    try {
      solve_ik(c.robot, c.chain, "palm_link", palm_target, q, c.ik);
    } catch (const ModelError&) {
      return std::nullopt;
    }
    TouchFrame frame;
    frame.t_s = k * config.tick_s, frame.joints = q, frame.object_pose = pose;
    const LinkPoses poses = c.robot.forward_kinematics(q);
    SphereCloud all;
    c.robot.spheres_in_root(poses, {}, all);
    frame.contacts = true_contacts(all, object_scene(c.object, c.mesh, pose));
    frame.forces_on_robot_n = contact_forces(frame.contacts, sliding, config);
    if (!tick_usable(c, approach, k, all, poses, frame.contacts)) return std::nullopt;
    touch.frames.push_back(std::move(frame));
  }
  // A touch whose contact is gone by the hold (a rounded face turning away under the push) has
  // nothing to score at the frame a user acts on: the next style is tried instead.
  if (touch.frames.back().contacts.empty()) return std::nullopt;
  return touch;
}

}  // namespace

std::vector<SimulatedTouch> plan_touches(const RobotModel& robot, const SensorModel& sensors, const std::string& object,
                                         const TriangleMesh& mesh, int count, const TouchPlanConfig& config) {
  config.validate();
  if (count < 0) throw InputError("touch plan: count must be >= 0");
  if (mesh.vertices.empty()) throw InputError("touch plan: object '" + object + "' has no vertices");
  const int palm = robot.link_index("palm_link");
  if (palm < 0) throw ModelError("touch plan: the robot has no palm_link");
  PlanContext context{robot, sensors, object, mesh, config, palm, arm_chain(robot, "palm_link"), {}, {}};
  // Damped least squares converges in tens of steps from a warm start; an unreachable target would
  // otherwise cost the whole grid of starts at 1000 steps each.
  context.ik.max_iterations = 150;
  const std::vector<std::string> hand =
      robot.links_in_subtree(sensors.force_torque_link >= 0 ? sensors.force_torque_link : palm);
  for (const auto& l : hand) context.hand_links.insert(robot.link_index(l));
  std::vector<Approach> approaches;
  for (const ApproachStyle style : config.styles) approaches.push_back(approach_of(robot, sensors, palm, hand, style));

  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : mesh.vertices) box.extend(v);
  const double height = box.max().z() - box.min().z();
  NoiseStream shift(config.seed, object + "/plan");
  const double shift_a = shift.uniform(), shift_b = shift.uniform();  // Cranley–Patterson rotation of the points
  std::vector<SimulatedTouch> touches;
  for (std::uint64_t candidate = 0; static_cast<int>(touches.size()) < count; ++candidate) {
    if (candidate >= 20 * static_cast<std::uint64_t>(count))
      throw InputError("touch plan: only " + std::to_string(touches.size()) + " of " + std::to_string(count) +
                       " touches of '" + object + "' are reachable without touching with the arm or the table");
    const double u = std::fmod(radical_inverse(candidate + 1, 2) + shift_a, 1.0);
    const double v = std::fmod(radical_inverse(candidate + 1, 3) + shift_b, 1.0);
    const double azimuth = (2 * u - 1) * config.max_azimuth_rad, elevation = v * config.max_elevation_rad;
    const Eigen::Vector3d d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                            -std::sin(elevation));
    NoiseStream aim_noise(config.seed, object + "/plan/" + std::to_string(candidate));
    const double h = aim_noise.uniform(config.aim_height_min, config.aim_height_max);
    Eigen::Isometry3d object_pose = Eigen::Isometry3d::Identity();
    object_pose.translation() = Eigen::Vector3d(config.object_xy_m.x(), config.object_xy_m.y(), 0.0);
    const Eigen::Vector3d aim =
        object_pose * Eigen::Vector3d(box.center().x(), box.center().y(), box.min().z() + h * height);
    // The scheduled style first; where it cannot touch as planned (a pads touch whose first contact is
    // not on pads, e.g. a flat face wider than the fingers, which the palm's edge meets first) the
    // next style, so every candidate direction is used.
    const Scene at_rest = object_scene(object, mesh, object_pose);  // one scene for every style tried
    for (std::size_t k = 0; k < approaches.size(); ++k)
      if (auto touch = try_touch(context, approaches[(touches.size() + k) % approaches.size()], object_pose, at_rest,
                                 aim, d, static_cast<int>(touches.size()))) {
        touches.push_back(std::move(*touch));
        break;
      }
  }
  return touches;
}

}  // namespace contactfuse
