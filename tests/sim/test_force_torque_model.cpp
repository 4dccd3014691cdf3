// The simulated wrist force-torque sensor on the shipped robot: the summed wrench of several contacts
// is exact with the noise off, and with it on, the readings' mean is bias + gravity residual and their
// spread the configured σ per axis (tolerances: five standard errors of the sampling distribution).
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/sim/force_torque_model.hpp"

namespace contactfuse {
namespace {

struct Fixture {
  RobotDescription model = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  LinkPoses home = model.robot.forward_kinematics({});
  LinkPoses turned = model.robot.forward_kinematics(
      {{"arm_joint_2", 0.6}, {"arm_joint_4", -1.2}, {"arm_joint_6", 0.9}, {"arm_joint_7", 0.4}});
  [[nodiscard]] int link(const std::string& name) const { return model.robot.link_index(name); }
  [[nodiscard]] ContactForce at(const std::string& link_name, const Eigen::Vector3d& in_link,
                                const Eigen::Vector3d& force, const LinkPoses& poses) const {
    ContactForce c;
    c.contact.link = link(link_name);
    c.contact.position_m = poses[static_cast<std::size_t>(c.contact.link)] * in_link;
    c.force_n = force;
    return c;
  }
};

TEST(ForceTorqueModel, TwoContactsSumExactlyWithTheNoiseOff) {
  const Fixture f;
  ForceTorqueModelConfig quiet;
  quiet.noise_scale = 0;
  ForceTorqueModel ft(f.model.robot, f.model.sensors.force_torque_link, quiet, 1);
  ft.start_touch(NoiseStream(1, "t/0/force_torque"), f.home);
  const std::vector<ContactForce> contacts = {
      f.at("finger_1_distal", {0.0099, 0, 0.0275}, {0.3, -2.0, 0.5}, f.turned),
      f.at("palm_link", {0.02, 0.01, 0.06}, {-1.0, 0.2, 3.0}, f.turned),
      f.at("arm_link_3", {0.0, 0.05, 0.1}, {50, 50, 50}, f.turned)};  // above the sensor: not felt
  const Eigen::Isometry3d& s = f.turned[static_cast<std::size_t>(f.model.sensors.force_torque_link)];
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d p = s.inverse() * contacts[i].contact.position_m,
                          fi = s.linear().transpose() * contacts[i].force_n;
    force += fi, torque += p.cross(fi);  // in the sensor frame: f and p × f
  }
  const Wrench w = ft.measure(contacts, f.turned);
  EXPECT_LT((w.force_n - force).norm(), 1e-12) << w.force_n.transpose();
  EXPECT_LT((w.torque_nm - torque).norm(), 1e-12) << w.torque_nm.transpose();
  EXPECT_TRUE(ft.gravity_residual(f.turned).force_n.isZero(0)) << "no compensation error without noise";
  const Wrench exact = ft.contact_wrench(contacts, f.turned);
  EXPECT_LT((exact.force_n - force).norm(), 1e-12);
}

TEST(ForceTorqueModel, ReadingsAreBiasPlusGravityResidualWithSigmaPerAxis) {
  const Fixture f;
  ForceTorqueModelConfig config;
  config.drift_force_sigma_n = config.drift_torque_sigma_nm = 0;  // drift is tested below
  ForceTorqueModel ft(f.model.robot, f.model.sensors.force_torque_link, config, 5);
  ft.start_touch(NoiseStream(5, "box/0/force_torque"), f.home);
  EXPECT_LT(ft.gravity_residual(f.home).force_n.norm(), 1e-12) << "tared at home";

  // The residual turned away from home, from the compensation's mass and CoM (m̂, ĉ): e(R) − e(R_home)
  // with e = ((m − m̂) g_s, c × m g_s − ĉ × m̂ g_s), g_s the gravity in the sensor frame.
  const auto e = [&](const LinkPoses& p) {
    const Eigen::Vector3d g = p[static_cast<std::size_t>(f.model.sensors.force_torque_link)].linear().transpose() *
                              Eigen::Vector3d(0, 0, -9.81);
    const double m = config.hand_mass_kg, mh = ft.estimated_mass_kg();
    return Wrench{(m - mh) * g, config.hand_com_m.cross(m * g) - ft.estimated_com_m().cross(mh * g)};
  };
  const Wrench expected_residual{e(f.turned).force_n - e(f.home).force_n, e(f.turned).torque_nm - e(f.home).torque_nm};
  const Wrench residual = ft.gravity_residual(f.turned);
  EXPECT_LT((residual.force_n - expected_residual.force_n).norm(), 1e-12);
  EXPECT_LT((residual.torque_nm - expected_residual.torque_nm).norm(), 1e-12);
  EXPECT_GT(residual.force_n.norm() + residual.torque_nm.norm(), 1e-4) << "the mass and CoM errors show when turned";
  EXPECT_LT(residual.force_n.norm(), 1.0);

  const int n = 100000;
  Eigen::Matrix<double, 6, 1> sum = Eigen::Matrix<double, 6, 1>::Zero(), sum2 = sum;
  for (int i = 0; i < n; ++i) {
    const Wrench w = ft.measure({}, f.turned);
    Eigen::Matrix<double, 6, 1> x;
    x << w.force_n, w.torque_nm;
    sum += x, sum2 += x.cwiseProduct(x);
  }
  for (int a = 0; a < 6; ++a) {
    const double sigma = a < 3 ? config.force_sigma_n : config.torque_sigma_nm;
    const double expected =
        a < 3 ? ft.bias().force_n[a] + residual.force_n[a] : ft.bias().torque_nm[a - 3] + residual.torque_nm[a - 3];
    const double mean = sum[a] / n, sd = std::sqrt(sum2[a] / n - mean * mean);
    EXPECT_NEAR(mean, expected, 5 * sigma / std::sqrt(n)) << "axis " << a;
    EXPECT_NEAR(sd, sigma, 5 * sigma / std::sqrt(2.0 * n)) << "axis " << a;
  }
}

TEST(ForceTorqueModel, BiasIsDrawnPerTouchAndDriftWalks) {
  const Fixture f;
  const ForceTorqueModelConfig config;
  ForceTorqueModel ft(f.model.robot, f.model.sensors.force_torque_link, config, 9);
  const int touches = 4000;
  double sum2_f = 0, sum2_t = 0;
  for (int k = 0; k < touches; ++k) {
    ft.start_touch(NoiseStream(9, stream_key("box", k, "force_torque")), f.home);
    sum2_f += ft.bias().force_n.squaredNorm(), sum2_t += ft.bias().torque_nm.squaredNorm();
  }
  const double axes = 3.0 * touches;
  EXPECT_NEAR(std::sqrt(sum2_f / axes), config.bias_force_sigma_n, 5 * config.bias_force_sigma_n / std::sqrt(2 * axes));
  EXPECT_NEAR(std::sqrt(sum2_t / axes), config.bias_torque_sigma_nm,
              5 * config.bias_torque_sigma_nm / std::sqrt(2 * axes));

  // Drift alone, over many touches of 100 readings: the last reading's variance is 100 σ_drift².
  ForceTorqueModelConfig drift_only;
  drift_only.force_sigma_n = drift_only.torque_sigma_nm = drift_only.bias_force_sigma_n =
      drift_only.bias_torque_sigma_nm = 0;
  drift_only.mass_error_fraction = drift_only.com_error_sigma_m = 0;
  ForceTorqueModel walk(f.model.robot, f.model.sensors.force_torque_link, drift_only, 2);
  double sum2 = 0;
  const int runs = 2000;
  for (int k = 0; k < runs; ++k) {
    walk.start_touch(NoiseStream(2, stream_key("walk", k, "force_torque")), f.home);
    Wrench w;
    for (int i = 0; i < 100; ++i) w = walk.measure({}, f.home);
    sum2 += w.force_n.squaredNorm();
  }
  const double expected = 10 * drift_only.drift_force_sigma_n;  // √100 σ
  EXPECT_NEAR(std::sqrt(sum2 / (3.0 * runs)), expected, 5 * expected / std::sqrt(2 * 3.0 * runs));

  // The same seed and key give the same readings.
  ForceTorqueModel a(f.model.robot, f.model.sensors.force_torque_link, config, 3), b = a;
  a.start_touch(NoiseStream(3, "x/1/force_torque"), f.home);
  b.start_touch(NoiseStream(3, "x/1/force_torque"), f.home);
  EXPECT_EQ(a.measure({}, f.turned).force_n, b.measure({}, f.turned).force_n);
}

TEST(ForceTorqueModel, ConfigAndInputsAreChecked) {
  const Fixture f;
  ForceTorqueModelConfig bad;
  bad.com_error_sigma_m = -0.001;
  EXPECT_FALSE(bad == ForceTorqueModelConfig{});
  try {
    bad.validate();
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("com_error_sigma_m"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ForceTorqueModel(f.model.robot, -1, {}, 1), ModelError);
  ForceTorqueModel ft(f.model.robot, f.model.sensors.force_torque_link, {}, 1);
  EXPECT_THROW((void)ft.measure({}, LinkPoses(2)), InputError);
}

}  // namespace
}  // namespace contactfuse
