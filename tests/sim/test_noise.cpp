// The seeded noise of the simulated sensors and the joint encoders: statistics on fixed seeds within
// tolerances of five standard errors of the sampling distribution (a false failure about once in 10^6
// runs, and since the seeds are fixed, never once it passes), determinism, independent streams.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "contactfuse/sim/sensor_models.hpp"

namespace contactfuse {
namespace {

constexpr int kSamples = 100000;

struct Moments {
  double mean = 0, sd = 0;
};
template <class Draw>
Moments moments(Draw draw, int n = kSamples) {
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = draw();
    sum += x, sum2 += x * x;
  }
  const double mean = sum / n;
  return {mean, std::sqrt((sum2 - n * mean * mean) / (n - 1))};
}

TEST(Noise, GaussianHasUnitVarianceAndNormalTails) {
  NoiseStream s(1, "test/gaussian");
  std::vector<double> x(kSamples);
  for (double& v : x) v = s.gaussian();
  double sum = 0, sum2 = 0;
  int within_one = 0, beyond_three = 0;
  for (const double v : x) sum += v, sum2 += v * v, within_one += std::abs(v)<1, beyond_three += std::abs(v)> 3;
  const double n = kSamples, mean = sum / n, sd = std::sqrt((sum2 - n * mean * mean) / (n - 1));
  EXPECT_NEAR(mean, 0.0, 5 / std::sqrt(n));  // SE of the mean: σ/√n
  EXPECT_NEAR(sd, 1.0, 5 / std::sqrt(2 * n));  // SE of the sd of a normal: σ/√(2n)
  const double p1 = 0.682689492, p3 = 0.002699796;  // P(|Z| < 1), P(|Z| > 3)
  EXPECT_NEAR(within_one / n, p1, 5 * std::sqrt(p1 * (1 - p1) / n));
  EXPECT_NEAR(beyond_three / n, p3, 5 * std::sqrt(p3 * (1 - p3) / n));
  const Moments scaled = moments([&] { return s.gaussian(0.05); });
  EXPECT_NEAR(scaled.sd, 0.05, 5 * 0.05 / std::sqrt(2.0 * kSamples));
}

TEST(Noise, UniformIsUniformOnTheUnitInterval) {
  NoiseStream s(7, "test/uniform");
  double lo = 1, hi = 0;
  const Moments m = moments([&] {
    const double u = s.uniform();
    lo = std::min(lo, u), hi = std::max(hi, u);
    return u;
  });
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  const double sd = std::sqrt(1.0 / 12);
  EXPECT_NEAR(m.mean, 0.5, 5 * sd / std::sqrt(kSamples));
  EXPECT_NEAR(m.sd, sd, 5 * 0.3 / std::sqrt(kSamples));  // SE of the sd of U(0,1): ≈ 0.26/√n
  int hits = 0;
  for (int i = 0; i < kSamples; ++i) hits += s.bernoulli(0.01);
  EXPECT_NEAR(hits / double(kSamples), 0.01, 5 * std::sqrt(0.01 * 0.99 / kSamples));
}

TEST(Noise, SameSeedAndKeySameStreamOtherwiseUnrelated) {
  NoiseStream a(3, stream_key("box", 2, "tactile")), b(3, "box/2/tactile");
  EXPECT_EQ(a, b);
  NoiseStream other_key(3, stream_key("box", 3, "tactile")), other_seed(4, "box/2/tactile");
  int equal_key = 0, equal_seed = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    equal_key += x == other_key.next_u64(), equal_seed += x == other_seed.next_u64();
  }
  EXPECT_EQ(equal_key, 0);
  EXPECT_EQ(equal_seed, 0);
  // Fixed values: the stream is part of the experiment's reproducibility, on any compiler.
  // The exact numbers are pinned: a change to the seeding or the generator changes every simulated touch.
  NoiseStream fixed(1, "box/0/force_torque");
  EXPECT_EQ(fixed.next_u64(), 9025700731313585619ULL);
  EXPECT_EQ(fixed.uniform(), 0.76617090739969917);
  EXPECT_NEAR(fixed.gaussian(), 0.16258083565529913, 1e-15);  // libm's log, cos may differ in the last bit
  EXPECT_DOUBLE_EQ(scaled_probability(0.3, 5.0), 1.0);
  EXPECT_DOUBLE_EQ(scaled_probability(0.3, 0.5), 0.15);
  EXPECT_DOUBLE_EQ(scaled_probability(0.3, 0.0), 0.0);
}

TEST(EncoderModel, BiasPerRunAndWhiteNoisePerReading) {
  const EncoderModelConfig config;
  const EncoderModel encoders(config, 11, "box/0/encoders");
  const JointValues truth = {{"arm_joint_2", 0.6}, {"finger_1_distal_joint", -0.3}};
  NoiseStream noise(11, "box/0/encoders/white");
  double sum_arm = 0, sum2_arm = 0, sum_finger = 0, sum2_finger = 0;
  for (int i = 0; i < kSamples; ++i) {
    const JointValues q = encoders.measure(truth, noise);
    const double a = q.at("arm_joint_2") - 0.6 - encoders.bias_rad("arm_joint_2");
    const double f = q.at("finger_1_distal_joint") + 0.3 - encoders.bias_rad("finger_1_distal_joint");
    sum_arm += a, sum2_arm += a * a, sum_finger += f, sum2_finger += f * f;
  }
  const double n = kSamples;
  EXPECT_NEAR(sum_arm / n, 0.0, 5 * config.arm_noise_sigma_rad / std::sqrt(n)) << "the bias is constant";
  EXPECT_NEAR(std::sqrt(sum2_arm / n), config.arm_noise_sigma_rad, 5 * config.arm_noise_sigma_rad / std::sqrt(2 * n));
  EXPECT_NEAR(std::sqrt(sum2_finger / n), config.finger_noise_sigma_rad,
              5 * config.finger_noise_sigma_rad / std::sqrt(2 * n));
  EXPECT_TRUE(encoders.is_finger("finger_1_distal_joint"));
  EXPECT_FALSE(encoders.is_finger("arm_joint_2"));

  // The biases over many joints: N(0, σ_bias) for each class.
  const int joints = 4000;
  const Moments arm =
      moments([&, i = 0]() mutable { return encoders.bias_rad("arm_joint_" + std::to_string(i++)); }, joints);
  const Moments finger =
      moments([&, i = 0]() mutable { return encoders.bias_rad("finger_j" + std::to_string(i++)); }, joints);
  EXPECT_NEAR(arm.mean, 0.0, 5 * config.arm_bias_sigma_rad / std::sqrt(joints));
  EXPECT_NEAR(arm.sd, config.arm_bias_sigma_rad, 5 * config.arm_bias_sigma_rad / std::sqrt(2.0 * joints));
  EXPECT_NEAR(finger.sd, config.finger_bias_sigma_rad, 5 * config.finger_bias_sigma_rad / std::sqrt(2.0 * joints));

  // noise_scale 0: the readings are the truth; the config is checked.
  EncoderModelConfig quiet;
  quiet.noise_scale = 0;
  EXPECT_EQ(EncoderModel(quiet, 11, "k").measure(truth, noise), truth);
  EncoderModelConfig bad;
  bad.finger_noise_sigma_rad = -1;
  EXPECT_FALSE(bad == EncoderModelConfig{});
  try {
    bad.validate();
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("finger_noise_sigma_rad"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace contactfuse
