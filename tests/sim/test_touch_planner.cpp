// Simulated touches on the shipped robot and box: the timeline, the exact first contact, the push.
#include <gtest/gtest.h>

#include "contactfuse/sim/touch_planner.hpp"
#include "test_util.hpp"

namespace contactfuse {
namespace {

TEST(TouchPlanner, TouchesFollowTheTimelineWithExactFirstContact) {
  const RobotDescription model = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const TriangleMesh box = TriangleMesh::load_obj(CONTACTFUSE_DATA_DIR "/objects/box.obj");
  TouchPlanConfig config;
  const int n = test::sized(3, 1);  // one touch under the sanitizers: 6 s there
  const auto touches = plan_touches(model.robot, model.sensors, "box", box, n, config);
  ASSERT_EQ(touches.size(), static_cast<std::size_t>(n));
  const std::vector<std::string> hand = model.robot.links_in_subtree(model.sensors.force_torque_link);
  for (const SimulatedTouch& t : touches) {
    SCOPED_TRACE("touch " + std::to_string(t.index));
    ASSERT_EQ(t.frames.size(), static_cast<std::size_t>(config.ticks));
    EXPECT_NEAR(t.direction.norm(), 1.0, 1e-12);
    EXPECT_GE(t.direction.x(), 0.0) << "away from the robot";
    for (int k = 0; k < config.contact_tick; ++k)
      EXPECT_TRUE(t.frames[static_cast<std::size_t>(k)].contacts.empty()) << k;
    const TouchFrame& first = t.frames[static_cast<std::size_t>(config.contact_tick)];
    ASSERT_FALSE(first.contacts.empty());
    for (const TrueContact& c : first.contacts) EXPECT_LT(c.depth_m, 1e-5) << "first contact is a touch, not a push";
    const TouchFrame& last = t.frames.back();
    ASSERT_FALSE(last.contacts.empty()) << "the hand holds against the object";
    for (std::size_t i = 0; i < last.contacts.size(); ++i) {
      const TrueContact& c = last.contacts[i];
      EXPECT_GT(c.depth_m, 0.0);
      EXPECT_LE(c.depth_m, config.push_per_tick_m * config.push_ticks + 1e-9);
      const std::string& link = model.robot.links()[static_cast<std::size_t>(c.link)].name;
      EXPECT_NE(std::find(hand.begin(), hand.end(), link), hand.end()) << link << " is not part of the hand";
      const Eigen::Vector3d& f = last.forces_on_robot_n[i];
      const double normal_n = config.contact_stiffness_n_per_m * c.depth_m;
      EXPECT_NEAR(f.dot(c.normal), normal_n, 1e-9) << "the normal part is the stiffness law";
      EXPECT_LE((f - f.dot(c.normal) * c.normal).norm(), config.friction_coefficient * normal_n + 1e-9)
          << "Coulomb's bound";
    }
    const double slid = (last.object_pose.translation() - t.frames.front().object_pose.translation()).norm();
    EXPECT_GT(slid, 0.0) << "the push moved the object";
    EXPECT_LE(slid, config.push_per_tick_m * config.push_ticks);
  }
  // Deterministic for a seed, different for another.
  const auto again = plan_touches(model.robot, model.sensors, "box", box, n, config);
  for (std::size_t i = 0; i < touches.size(); ++i) EXPECT_EQ(again[i].direction, touches[i].direction);
  config.seed = 2;
  const auto other = plan_touches(model.robot, model.sensors, "box", box, 1, config);
  EXPECT_NE(other[0].direction, touches[0].direction);
  // Friction opposes the hand's motion across the surface; a fixed object stays where it is.
  TouchPlanConfig fixed = config;
  fixed.object_fixed = true, fixed.seed = 1;
  const auto held = plan_touches(model.robot, model.sensors, "box", box, n, fixed);
  TouchPlanConfig frictionless = fixed;
  frictionless.friction_coefficient = 0.0;
  const auto smooth = plan_touches(model.robot, model.sensors, "box", box, n, frictionless);
  ASSERT_EQ(held.size(), static_cast<std::size_t>(n));
  bool some_tangential = false;
  for (std::size_t i = 0; i < held.size(); ++i) {
    EXPECT_EQ(held[i].frames.back().object_pose.translation(), held[i].frames.front().object_pose.translation())
        << "fixed";
    for (const TrueContact& c : held[i].frames.back().contacts) EXPECT_LE(c.depth_m, fixed.fixed_push_m + 1e-9);
    const TouchFrame& a = held[i].frames.back();
    const TouchFrame& b = smooth[i].frames.back();
    ASSERT_EQ(a.contacts.size(), b.contacts.size()) << "friction changes forces, not where the contacts are";
    for (std::size_t k = 0; k < a.contacts.size(); ++k) {
      const Eigen::Vector3d tangential =
          a.forces_on_robot_n[k] - a.forces_on_robot_n[k].dot(a.contacts[k].normal) * a.contacts[k].normal;
      some_tangential = some_tangential || tangential.norm() > 0.1 * a.forces_on_robot_n[k].dot(a.contacts[k].normal);
      EXPECT_LE(tangential.dot(held[i].direction), 1e-9) << "friction on the robot resists the hand's motion";
      EXPECT_NEAR(
          (b.forces_on_robot_n[k] - b.forces_on_robot_n[k].dot(b.contacts[k].normal) * b.contacts[k].normal).norm(),
          0.0, 1e-9);
    }
  }
  EXPECT_TRUE(some_tangential) << "a touch not square to the surface feels friction";
  config.push_ticks = 100;
  EXPECT_THROW((void)plan_touches(model.robot, model.sensors, "box", box, 1, config), InputError);
}

TEST(TouchPlanner, PadTouchesMeetWithThePadsOftenTwoFingersAtOnce) {
  const RobotDescription model = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const TriangleMesh cylinder = TriangleMesh::load_obj(CONTACTFUSE_DATA_DIR "/objects/cylinder.obj");
  TouchPlanConfig config;
  // Fingertip and pads alternate; under the sanitizers, two pads touches only (the fingertip's are
  // the other tests').
  config.styles = {ApproachStyle::kFingertip, ApproachStyle::kPads};
  if (test::kSanitized) config.styles = {ApproachStyle::kPads};
  const int n = test::sized(6, 2);
  const auto touches = plan_touches(model.robot, model.sensors, "cylinder", cylinder, n, config);
  ASSERT_EQ(touches.size(), static_cast<std::size_t>(n));
  std::size_t on_pads = 0, two_contacts = 0, pads_touches = 0;
  for (const SimulatedTouch& t : touches) {
    SCOPED_TRACE("touch " + std::to_string(t.index));
    pads_touches += t.style == ApproachStyle::kPads;
    const TouchFrame& last = t.frames.back();
    const LinkPoses poses = model.robot.forward_kinematics(last.joints);
    for (const TrueContact& c : last.contacts) {
      const std::string& link = model.robot.links()[static_cast<std::size_t>(c.link)].name;
      if (t.style == ApproachStyle::kFingertip) {
        EXPECT_EQ(link, "finger_1_distal") << "finger 1's tip leads";
        continue;
      }
      // A pad touch of the cylinder's vertical wall: a straight finger's pad, near its centre.
      for (const TactilePad& pad : model.sensors.pads) {
        if (pad.link != c.link) continue;
        const Eigen::Vector3d q = (poses[static_cast<std::size_t>(pad.link)] * pad.origin).inverse() * c.position_m;
        if (std::abs(q.x()) <= pad.rows * pad.pitch_m / 2 && std::abs(q.y()) <= pad.cols * pad.pitch_m / 2) ++on_pads;
      }
    }
    if (t.style == ApproachStyle::kPads && last.contacts.size() >= 2) ++two_contacts;
  }
  EXPECT_GE(pads_touches, 2u) << "the styles alternate (a pads candidate that cannot meet with its pads falls back)";
  EXPECT_GE(on_pads, pads_touches) << "every pads touch meets with its pads";
  EXPECT_GE(two_contacts, 1u) << "the two straight fingers meet the wall together";
  config.styles.clear();
  EXPECT_THROW(config.validate(), InputError);
}

TEST(TouchPlanner, PalmTouchesMeetWithThePalmsSideFace) {
  const RobotDescription model = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  const TriangleMesh box = TriangleMesh::load_obj(CONTACTFUSE_DATA_DIR "/objects/box.obj");
  TouchPlanConfig config;
  config.styles = {ApproachStyle::kPalm};
  const int n = test::sized(2, 1);
  const auto touches = plan_touches(model.robot, model.sensors, "box", box, n, config);
  ASSERT_EQ(touches.size(), static_cast<std::size_t>(n));
  const int palm = model.robot.link_index("palm_link");
  for (const SimulatedTouch& t : touches) {
    SCOPED_TRACE("touch " + std::to_string(t.index));
    EXPECT_EQ(t.style, ApproachStyle::kPalm);
    EXPECT_STREQ(approach_style_name(t.style), "palm");
    const TouchFrame& first = t.frames[static_cast<std::size_t>(config.contact_tick)];
    const LinkPoses poses = model.robot.forward_kinematics(first.joints);
    std::size_t on_side = 0;
    for (const TrueContact& c : first.contacts) {
      if (c.link != palm) continue;
      const Eigen::Vector3d q = poses[static_cast<std::size_t>(palm)].inverse() * c.position_m;
      on_side += q.y() > 0.045;  // the palm's +y side face is at 0.055 (its spheres)
    }
    EXPECT_GE(on_side, 1u) << "the palm's side face leads";
    EXPECT_FALSE(t.frames.back().contacts.empty()) << "the hold keeps the contact";
  }
  // The sprayer's rounded body can turn away from the palm under the push: a touch that has lost its
  // contact by the hold is not planned (there would be nothing to score at the frame a user acts on).
  const TriangleMesh sprayer = TriangleMesh::load_obj(CONTACTFUSE_DATA_DIR "/objects/sprayer.obj");
  config.styles = {ApproachStyle::kFingertip, ApproachStyle::kPads, ApproachStyle::kPalm};
  for (const SimulatedTouch& t :
       plan_touches(model.robot, model.sensors, "sprayer", sprayer, test::sized(9, 3), config))
    EXPECT_FALSE(t.frames.back().contacts.empty())
        << "sprayer touch " << t.index << " (" << approach_style_name(t.style) << ")";
}

}  // namespace
}  // namespace contactfuse
