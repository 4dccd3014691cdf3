// The force-torque reading's conditioning before its line of action: the offset learnt on
// contact-free readings (wrench_bias.hpp) and a steady contact's mean (steady_wrench.hpp).
#include <cmath>

#include <gtest/gtest.h>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/generators/steady_wrench.hpp"
#include "contactfuse/generators/wrench_bias.hpp"

namespace contactfuse {
namespace {

Wrench reading(double fx, double fy, double fz, double tx = 0, double ty = 0, double tz = 0) {
  return Wrench{Eigen::Vector3d(fx, fy, fz), Eigen::Vector3d(tx, ty, tz)};
}

TEST(WrenchBias, LearnsTheOffsetOnFreeReadingsAndHoldsItThroughAContact) {
  WrenchBias bias;  // min_frames 3, window 20, gate 0.5 N
  const Wrench offset = reading(0.2, -0.1, 0.3, 0.004, -0.002, 0.001);
  // Warming up: the first three free readings pass unchanged.
  for (int k = 0; k < 3; ++k) {
    const Wrench out = bias.remove(offset);
    EXPECT_TRUE(out.force_n.isApprox(offset.force_n)) << k;
    EXPECT_EQ(bias.frames(), k + 1);
  }
  EXPECT_TRUE(bias.offset().force_n.isApprox(offset.force_n));
  EXPECT_TRUE(bias.offset().torque_nm.isApprox(offset.torque_nm));
  // A 2 N push: its reading less the offset is the contact's wrench, and it is not learnt.
  const Wrench push = reading(2.2, -0.1, 0.3, 0.004, 0.398, 0.001);
  for (int k = 0; k < 5; ++k) {
    const Wrench out = bias.remove(push);
    EXPECT_NEAR(out.force_n.x(), 2.0, 1e-12);
    EXPECT_NEAR(out.force_n.norm(), 2.0, 1e-12);
    EXPECT_NEAR(out.torque_nm.y(), 0.4, 1e-12);
  }
  EXPECT_EQ(bias.frames(), 3) << "a reading off the offset by more than the gate is a contact";
  // Released, the sensor drifts: the window follows, up to 20 readings.
  for (int k = 0; k < 30; ++k) (void)bias.remove(reading(0.3, -0.1, 0.3));
  EXPECT_EQ(bias.frames(), 20);
  EXPECT_NEAR(bias.offset().force_n.x(), 0.3, 1e-12);
}

TEST(WrenchBias, ALogThatStartsInContactLearnsNothingUntilTheContactEnds) {
  WrenchBias bias;
  for (int k = 0; k < 5; ++k) {
    const Wrench out = bias.remove(reading(3.0, 0, 0));
    EXPECT_DOUBLE_EQ(out.force_n.x(), 3.0) << "no estimate, so the reading as it is";
  }
  EXPECT_EQ(bias.frames(), 0);
  // While warming up an offset under warmup_gate_n (1 N) is learnt although it exceeds gate_n.
  for (int k = 0; k < 3; ++k) (void)bias.remove(reading(0.8, 0, 0));
  EXPECT_EQ(bias.frames(), 3);
  EXPECT_NEAR(bias.remove(reading(0.8, 0, 0)).force_n.norm(), 0.0, 1e-12);
}

TEST(WrenchBias, OffPassesReadingsAndBadInputIsNamed) {
  WrenchBiasConfig off;
  off.enabled = false;
  WrenchBias none(off);
  for (int k = 0; k < 5; ++k) (void)none.remove(reading(0.2, 0, 0));
  EXPECT_DOUBLE_EQ(none.remove(reading(0.2, 0, 0)).force_n.x(), 0.2);
  WrenchBias bias;
  EXPECT_THROW((void)bias.remove(reading(std::nan(""), 0, 0)), InputError);
  for (const auto& bad : {WrenchBiasConfig{true, 0, 20, 0.5, 1.0}, WrenchBiasConfig{true, 5, 4, 0.5, 1.0},
                          WrenchBiasConfig{true, 3, 20, 0.0, 1.0}, WrenchBiasConfig{true, 3, 20, std::nan(""), 1.0},
                          WrenchBiasConfig{true, 3, 20, 0.5, 0.0}})
    EXPECT_THROW(WrenchBias{bad}, InputError);
}

TEST(SteadyWrench, AveragesAgreeingReadingsAndRestartsWhenThePushChanges) {
  SteadyWrench steady;  // max 5, gate 0.5 N, 3 cm
  // A 2 N push along x at 20 cm along z from the sensor, with ±0.1 N of noise on y.
  const double noise[6] = {0.1, -0.1, 0.1, -0.1, 0.1, -0.1};
  Wrench last;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d f(2.0, noise[k], 0.0), p(0, 0, 0.2);
    last = steady.average(Wrench{f, p.cross(f)});
  }
  EXPECT_EQ(steady.frames(), 5);
  EXPECT_NEAR(last.force_n.y(), -0.02, 1e-12) << "the mean of the last five";
  EXPECT_NEAR(last.force_n.x(), 2.0, 1e-12);
  // The push doubles: the run restarts at that reading, which passes as it is.
  const Wrench doubled = steady.average(reading(4.0, 0, 0, 0, 0.8, 0));
  EXPECT_EQ(steady.frames(), 1);
  EXPECT_DOUBLE_EQ(doubled.force_n.x(), 4.0);
  // The same force 5 cm further along the finger: its line moved, the run restarts.
  (void)steady.average(reading(4.0, 0, 0, 0, 0.8, 0));
  EXPECT_EQ(steady.frames(), 2);
  (void)steady.average(reading(4.0, 0, 0, 0, 1.0, 0));
  EXPECT_EQ(steady.frames(), 1);
}

TEST(SteadyWrench, OffPassesReadingsAndBadInputIsNamed) {
  SteadyWrenchConfig off;
  off.enabled = false;
  SteadyWrench none(off);
  (void)none.average(reading(1, 0, 0));
  EXPECT_DOUBLE_EQ(none.average(reading(1.2, 0, 0)).force_n.x(), 1.2);
  SteadyWrench steady;
  EXPECT_THROW((void)steady.average(reading(0, 0, 0, std::nan(""))), InputError);
  for (const auto& bad : {SteadyWrenchConfig{true, 0, 0.5, 0.03}, SteadyWrenchConfig{true, 5, 0.0, 0.03},
                          SteadyWrenchConfig{true, 5, 0.5, -1.0}})
    EXPECT_THROW(SteadyWrench{bad}, InputError);
}

}  // namespace
}  // namespace contactfuse
