#include <gtest/gtest.h>

#include <random>

#include "tactile_grasp_controller/core/sensor_kinematics.h"
#include "test_support.h"

namespace core = tactile_grasp_controller::core;
using core::KinematicsError;
using core::SensorKinematics;

namespace {

SensorKinematics gripper() {
  const auto p = tgc_test::gripperParameters();
  return SensorKinematics(tgc_test::gripperUrdf(), p.base_link, p.joints, p.sensors);
}

SensorKinematics hand() {
  const auto p = tgc_test::handParameters();
  return SensorKinematics(tgc_test::handUrdf(), p.base_link, p.joints, p.sensors);
}

// Central finite differences of the sensor positions against the stacked Jacobian.
void expectJacobianMatchesFiniteDifferences(SensorKinematics& kinematics, std::uint32_t seed,
                                            double lower, double upper) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(lower, upper);
  const auto nj = static_cast<Eigen::Index>(kinematics.jointCount());
  const auto rows = static_cast<Eigen::Index>(3 * kinematics.sensorCount());
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(nj);
    for (Eigen::Index j = 0; j < nj; ++j) q(j) = uniform(rng);
    kinematics.update(q);
    const Eigen::MatrixXd jacobian = kinematics.jacobian();
    Eigen::MatrixXd numeric(rows, nj);
    const double h = 1e-6;
    for (Eigen::Index j = 0; j < nj; ++j) {
      Eigen::VectorXd plus = q, minus = q;
      plus(j) += h;
      minus(j) -= h;
      Eigen::VectorXd p_plus(rows), p_minus(rows);
      kinematics.update(plus);
      for (std::size_t s = 0; s < kinematics.sensorCount(); ++s) {
        p_plus.segment<3>(3 * s) = kinematics.position(s);
      }
      kinematics.update(minus);
      for (std::size_t s = 0; s < kinematics.sensorCount(); ++s) {
        p_minus.segment<3>(3 * s) = kinematics.position(s);
      }
      numeric.col(j) = (p_plus - p_minus) / (2 * h);
    }
    EXPECT_LT((numeric - jacobian).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
  }
}

}  // namespace

TEST(SensorKinematics, GripperForwardKinematicsAndNormals) {
  auto k = gripper();
  Eigen::VectorXd q(2);
  q << 0.02, 0.01;
  k.update(q);
  EXPECT_TRUE(k.position(0).isApprox(Eigen::Vector3d(0.08, 0.025, 0.0)));
  EXPECT_TRUE(k.position(1).isApprox(Eigen::Vector3d(0.08, -0.015, 0.0)));
  // Normals point at each other: the fingers oppose.
  EXPECT_TRUE(k.normal(0).isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_TRUE(k.normal(1).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_EQ(k.chainJoints(0), std::vector<int>{0});
  EXPECT_EQ(k.chainJoints(1), std::vector<int>{1});
  EXPECT_DOUBLE_EQ(k.limits(0).lower, 0.0);
  EXPECT_DOUBLE_EQ(k.limits(0).upper, 0.045);
}

TEST(SensorKinematics, GripperJacobianIsThePapersIdentityUpToAxisSigns) {
  auto k = gripper();
  k.update(Eigen::Vector2d(0.03, 0.03));
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(6, 2);
  expected(1, 0) = 1.0;
  expected(4, 1) = -1.0;
  EXPECT_TRUE(k.jacobian().isApprox(expected));
}

TEST(SensorKinematics, JacobianMatchesFiniteDifferences) {
  auto g = gripper();
  expectJacobianMatchesFiniteDifferences(g, 7, 0.0, 0.045);
  auto h = hand();
  expectJacobianMatchesFiniteDifferences(h, 11, -1.0, 1.0);
}

TEST(SensorKinematics, HandChainsShareThePalmJoint) {
  auto k = hand();
  EXPECT_EQ(k.chainJoints(0), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(k.chainJoints(1), (std::vector<int>{0, 4, 5, 6}));
  EXPECT_EQ(k.chainJoints(2), (std::vector<int>{0, 7, 8}));
  k.update(Eigen::VectorXd::Zero(9));
  // Straight fingers: fingertips at 5 cm from the axis, normals towards it.
  for (std::size_t s = 0; s < 3; ++s) {
    const Eigen::Vector3d p = k.position(s);
    EXPECT_NEAR(p.head<2>().norm(), 0.05, 1e-9);
    EXPECT_TRUE(k.normal(s).isApprox(-Eigen::Vector3d(p.x(), p.y(), 0).normalized(), 1e-9));
  }
}

TEST(SensorKinematics, ClearErrors) {
  const auto p = tgc_test::gripperParameters();
  const std::string urdf = tgc_test::gripperUrdf();
  auto expectError = [](auto build, const std::string& fragment) {
    try {
      build();
      ADD_FAILURE() << "expected KinematicsError containing '" << fragment << "'";
    } catch (const KinematicsError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expectError([&] { SensorKinematics("<robot", p.base_link, p.joints, p.sensors); },
              "not a valid URDF");
  expectError([&] { SensorKinematics(urdf, "wrist_link", p.joints, p.sensors); },
              "base_link 'wrist_link' is not a link");
  auto sensors = p.sensors;
  sensors[1].frame = "gripper_right_fingertip";
  expectError([&] { SensorKinematics(urdf, p.base_link, p.joints, sensors); },
              "sensor 'right': frame 'gripper_right_fingertip' is not a link");
  expectError(
      [&] {
        SensorKinematics(urdf, p.base_link, {"gripper_left_finger_joint", "gripper_thumb_joint"},
                         p.sensors);
      },
      "controlled joint 'gripper_thumb_joint' is not in robot");
  expectError(
      [&] { SensorKinematics(urdf, p.base_link, {"gripper_left_finger_joint"}, p.sensors); },
      "joint 'gripper_right_finger_joint' on the chain from 'gripper_link' is not "
      "controlled");
  expectError(
      [&] {
        SensorKinematics(urdf, p.base_link, {"gripper_left_fingertip_sensor_joint"}, p.sensors);
      },
      "must be revolute, continuous or prismatic");
  // A sensor whose chain is fixed joints only.
  auto hp = tgc_test::handParameters();
  hp.base_link = "palm";
  hp.joints = {"a_joint1"};
  hp.sensors.resize(1);
  hp.sensors[0].frame = "a_root";
  expectError([&] { SensorKinematics(tgc_test::handUrdf(), hp.base_link, hp.joints, hp.sensors); },
              "has no controlled joint");
  // A sensor that is not below the base.
  hp.base_link = "a_link1";
  hp.sensors[0].frame = "b_tip_sensor";
  expectError([&] { SensorKinematics(tgc_test::handUrdf(), hp.base_link, hp.joints, hp.sensors); },
              "is not controlled");
}
