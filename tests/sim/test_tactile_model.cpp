// The simulated tactile pad: where a contact presses it, how its load spreads, and the faults of a
// real array (false taxels, dead taxels) at their configured rates within binomial bounds (fixed
// seeds; bounds of 3.3 standard deviations, a 99.9 % interval).
#include <algorithm>
#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "contactfuse/sim/tactile_model.hpp"

namespace contactfuse {
namespace {

/// The shipped finger pads' grid (8 × 3 at 5 mm) on link 0, pad frame = root frame.
TactilePad pad_8x3() {
  TactilePad pad;
  pad.id = "test_pad";
  pad.link = 0;
  pad.rows = 8, pad.cols = 3;
  pad.pitch_m = 0.005;
  return pad;
}
const LinkPoses kPoses(1, Eigen::Isometry3d::Identity());

/// A contact pressing the pad (z = 0, normal out +z) at (x, y) with `load_n`, `depth_m` deep.
ContactForce press(double x, double y, double load_n, double depth_m = 0.0) {
  ContactForce c;
  c.contact.position_m = {x, y, 0.0};
  c.contact.normal = {0, 0, -1};  // object → robot: into the pad
  c.contact.depth_m = depth_m;
  c.contact.link = 0;
  c.force_n = {0, 0, -load_n};
  return c;
}

TEST(TactileModel, AContactAtATaxelCentreIsItsMaximumAndTheLoadSumsToGainTimesForce) {
  const TactilePad pad = pad_8x3();
  const TactileModel model(pad, {}, 1, "box/0");
  NoiseStream noise(1, "box/0/tactile");
  const Eigen::Vector3d centre = pad.taxel_in_link(5, 1);
  for (int frame = 0; frame < 20; ++frame) {
    const TactileReading r = model.measure(std::vector{press(centre.x(), centre.y(), 2.0, 0.001)}, kPoses, noise);
    ASSERT_EQ(r.values.size(), 24u);
    EXPECT_EQ(r.pad, "test_pad");
    const auto top = std::max_element(r.values.begin(), r.values.end()) - r.values.begin();
    if (!model.dead()[5 * 3 + 1]) {
      EXPECT_EQ(top, 5 * 3 + 1) << "frame " << frame;
    }
  }
  // Noise off: the footprint integrates to gain·F (σ = 1.5 mm at zero depth: the pad is 5σ wide).
  TactileModelConfig quiet;
  quiet.noise_scale = 0;
  const TactileModel exact(pad, quiet, 1, "box/0");
  const TactileReading r = exact.measure(std::vector{press(centre.x(), centre.y(), 2.0)}, kPoses, noise);
  EXPECT_NEAR(std::accumulate(r.values.begin(), r.values.end(), 0.0), 2.0, 0.01);
  EXPECT_TRUE(std::all_of(r.values.begin(), r.values.end(), [](double v) { return v >= 0; }));
  // Deeper contacts spread wider: the centre taxel holds less of the same load.
  const TactileReading deep = exact.measure(std::vector{press(centre.x(), centre.y(), 2.0, 0.004)}, kPoses, noise);
  EXPECT_LT(deep.values[16], r.values[16]);
  // Saturation and the ADC's steps.
  const TactileReading hard = exact.measure(std::vector{press(centre.x(), centre.y(), 100.0)}, kPoses, noise);
  EXPECT_DOUBLE_EQ(hard.values[16], quiet.saturation);
  for (const double v : r.values) EXPECT_NEAR(v / exact.step(), std::round(v / exact.step()), 1e-9);
}

TEST(TactileModel, ContactsOffThePadOrFacingAwayReadOnlyTheBaseline) {
  const TactilePad pad = pad_8x3();
  TactileModelConfig quiet;
  quiet.noise_scale = 0;  // also no baseline: an untouched pad reads exactly 0
  const TactileModel model(pad, quiet, 2, "k");
  NoiseStream noise(2, "k/tactile");
  ContactForce away = press(0, 0, 3.0);
  away.contact.normal = {0, 0, 1};  // the object is behind the pad
  ContactForce pulling = press(0, 0, 3.0);
  pulling.force_n = {0, 0, 3.0};  // pulls: no pressure
  const std::vector<ContactForce> off = {press(0.021, 0, 3.0), press(0, 0.008, 3.0), away, pulling, [] {
                                           ContactForce c = press(0, 0, 3.0);
                                           c.contact.position_m.z() = 0.01;
                                           return c;
                                         }()};
  for (const ContactForce& c : off) {
    const TactileReading r = model.measure(std::vector{c}, kPoses, noise);
    EXPECT_TRUE(std::all_of(r.values.begin(), r.values.end(), [](double v) { return v == 0; }))
        << c.contact.position_m.transpose();
  }
  EXPECT_TRUE(model.presses(press(0.0199, 0.0074, 1).contact, Eigen::Isometry3d::Identity())) << "the pad's corner";

  // With noise on, an untouched pad reads baseline + noise: every value stays near its baseline.
  const TactileModel noisy(pad, {}, 2, "k");
  TactileModelConfig no_spikes;
  no_spikes.spike_probability = 0;
  const TactileModel calm(pad, no_spikes, 2, "k");
  const TactileReading r = calm.measure(std::vector{press(0.03, 0, 3.0)}, kPoses, noise);
  for (std::size_t k = 0; k < r.values.size(); ++k)
    if (!calm.dead()[k]) {
      EXPECT_NEAR(r.values[k], calm.baseline()[k], 6 * no_spikes.noise_sigma + calm.step());
    }
  EXPECT_EQ(noisy.baseline(), calm.baseline()) << "the run's faults do not depend on the spike rate";
}

/// P(N(0, σ²) > t), the normal's upper tail.
double upper_tail(double t, double sigma) {
  return sigma > 0 ? 0.5 * std::erfc(t / (std::sqrt(2.0) * sigma)) : (t < 0 ? 1.0 : 0.0);
}

TEST(TactileModel, FalseTaxelsAndDeadTaxelsAtTheirRates) {
  const TactilePad pad = pad_8x3();
  TactileModelConfig config;
  config.spike_probability = 2e-3;  // ten times the default, for a count worth testing in 1e4 frames
  const TactileModel model(pad, config, 3, "box/1");
  const double floor = 0.05;  // the tactile generator's noise floor
  // A reading above the floor: the value, before rounding to a step, reaches the first step above it less half a step.
  const double threshold = (std::floor(floor / model.step()) + 1) * model.step() - model.step() / 2;
  double expected = 0, variance = 0;
  const int frames = 10000;
  for (std::size_t k = 0; k < model.dead().size(); ++k) {
    if (model.dead()[k]) continue;
    const double t = threshold - model.baseline()[k];
    double spike = 0;  // E over the spike's size U[min, max] of the tail, by the midpoint rule
    for (int m = 0; m < 200; ++m)
      spike += upper_tail(t - (config.spike_min + (m + 0.5) / 200 * (config.spike_max - config.spike_min)),
                          config.noise_sigma) /
               200;
    const double p =
        (1 - config.spike_probability) * upper_tail(t, config.noise_sigma) + config.spike_probability * spike;
    expected += frames * p, variance += frames * p * (1 - p);
  }
  NoiseStream noise(3, "box/1/tactile");
  int above = 0;
  for (int f = 0; f < frames; ++f) {
    const TactileReading r = model.measure({}, kPoses, noise);
    for (std::size_t k = 0; k < r.values.size(); ++k) above += r.values[k] > floor;
  }
  EXPECT_GT(expected, 100);
  EXPECT_NEAR(above, expected, 3.3 * std::sqrt(variance)) << "false taxels in " << frames << " frames";

  // Dead taxels: each one dead with dead_fraction, fixed per run; over many runs' pads, binomial.
  int dead = 0, taxels = 0;
  for (int run = 0; run < 2000; ++run) {
    const TactileModel m(pad, config, static_cast<std::uint64_t>(run), "box/0");
    dead += static_cast<int>(std::count(m.dead().begin(), m.dead().end(), 1)),
        taxels += static_cast<int>(m.dead().size());
  }
  const double p = config.dead_fraction;
  EXPECT_NEAR(dead, taxels * p, 3.3 * std::sqrt(taxels * p * (1 - p)));
  // A dead taxel reads 0 even when pressed; the same seed gives the same run.
  for (int run = 0; run < 200; ++run) {
    const TactileModel m(pad, config, static_cast<std::uint64_t>(run), "box/0");
    const auto it = std::find(m.dead().begin(), m.dead().end(), 1);
    if (it == m.dead().end()) continue;
    const int k = static_cast<int>(it - m.dead().begin());
    const Eigen::Vector3d c = pad.taxel_in_link(k / 3, k % 3);
    EXPECT_EQ(m.measure(std::vector{press(c.x(), c.y(), 3.0)}, kPoses, noise).values[static_cast<std::size_t>(k)], 0.0);
    EXPECT_EQ(TactileModel(pad, config, static_cast<std::uint64_t>(run), "box/0").dead(), m.dead());
    break;
  }
  TactileModelConfig bad;
  bad.spike_max = 0.01;  // below spike_min
  try {
    bad.validate();
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("spike_max"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(bad == TactileModelConfig{});
}

}  // namespace
}  // namespace contactfuse
