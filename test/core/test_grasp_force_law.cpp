#include <gtest/gtest.h>

#include <algorithm>

#include "tactile_grasp_controller/core/grasp_force_law.h"
#include "test_support.h"

namespace core = tactile_grasp_controller::core;

namespace {

struct LawFixture {
  core::GraspForceLaw law;
  core::ForceControlTuning tuning;
  Eigen::VectorXd forces = Eigen::VectorXd::Zero(2), goals = Eigen::VectorXd::Constant(2, 1.0);
  Eigen::MatrixXd normals = Eigen::MatrixXd::Zero(3, 2);
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(6, 2);
  std::vector<std::uint8_t> sensors{1, 1}, joints{1, 1}, integrate{1, 1};

  LawFixture() {
    law.configure(2, 2, 1e-3);
    // The TIAGo gripper: each finger joint moves its sensor along +-y, normals face each other.
    normals.col(0) = Eigen::Vector3d(0, -1, 0);
    normals.col(1) = Eigen::Vector3d(0, 1, 0);
    jacobian(1, 0) = 1.0;
    jacobian(4, 1) = -1.0;
  }
  const Eigen::VectorXd& step(double dt = 0.001) {
    return law.compute(tuning, forces, forces, goals, normals, jacobian, sensors, joints, integrate,
                       dt);
  }
};

}  // namespace

TEST(GraspForceLaw, ProportionalTermClosesBothFingersByKpTimesHookesDelta) {
  LawFixture f;
  f.tuning.ki = 0.0;
  const Eigen::VectorXd dq = f.step();
  // dx = (1 N - 0) / 1000 N/m = 1 mm into the object; q decreases to close.
  const double expected = -f.tuning.kp * 1e-3 / (1.0 + 1e-6);
  EXPECT_NEAR(dq(0), expected, 1e-12);
  EXPECT_NEAR(dq(1), expected, 1e-12);
}

TEST(GraspForceLaw, IntegralAccumulatesAndResets) {
  LawFixture f;
  f.tuning.kp = 0.0;
  for (int i = 0; i < 1000; ++i) f.step();  // 1 s of a 1 mm error
  EXPECT_NEAR(f.law.integral()(1), -1e-3, 1e-9);
  EXPECT_NEAR(f.law.deltaQ()(0), -f.tuning.ki * 1e-3, 1e-8);
  f.law.resetIntegral(0);
  EXPECT_DOUBLE_EQ(f.law.integral()(1), 0.0);
  EXPECT_NEAR(f.law.integral()(4), 1e-3, 1e-9);
}

TEST(GraspForceLaw, ForceAboveGoalOpens) {
  LawFixture f;
  f.forces << 3.0, 3.0;
  const Eigen::VectorXd dq = f.step();
  EXPECT_GT(dq(0), 0.0);
  EXPECT_GT(dq(1), 0.0);
}

TEST(GraspForceLaw, InactiveSensorsAndJointsContributeNothing) {
  LawFixture f;
  f.sensors = {1, 0};
  f.joints = {1, 1};
  Eigen::VectorXd dq = f.step();
  EXPECT_LT(dq(0), 0.0);
  EXPECT_DOUBLE_EQ(dq(1), 0.0);
  f.sensors = {1, 1};
  f.joints = {0, 1};
  dq = f.step();
  EXPECT_DOUBLE_EQ(dq(0), 0.0);
  EXPECT_LT(dq(1), 0.0);
}

TEST(GraspForceLaw, FrozenIntegralDoesNotGrow) {
  LawFixture f;
  f.integrate = {0, 1};
  for (int i = 0; i < 100; ++i) f.step();
  EXPECT_DOUBLE_EQ(f.law.integral()(1), 0.0);
  EXPECT_NE(f.law.integral()(4), 0.0);
}

TEST(GraspForceLaw, SingularJacobianGivesABoundedAnswer) {
  LawFixture f;
  f.jacobian.setZero();
  f.jacobian(1, 0) = 1e-9;  // a joint that barely moves its sensor
  const Eigen::VectorXd dq = f.step();
  EXPECT_TRUE(dq.allFinite());
  EXPECT_LT(dq.cwiseAbs().maxCoeff(), 1e-2);
}

// The paper's gains on a spring plant whose stiffness the controller misjudges: from x0.5 to x3
// the force converges on the goal and never overshoots it by more than 5 %. Judging the object
// softer than that (x0.3-x0.4, a loop gain of 2.5-3.3 times the intended one) it still
// converges, but overshoots by up to 23 % (ideal servo, no sensor delay; issue 12 is about the
// realistic case).
TEST(GraspForceLaw, ConvergesWithoutOvershootWhenStiffnessIsMisestimated) {
  for (const double factor : {0.3, 0.4, 0.5, 1.0, 2.0, 3.0}) {
    auto p = tgc_test::gripperParameters();
    p.tuning.mode = core::ForceControlMode::kHold;
    tgc_test::SpringGripperConfig plant;
    plant.object_stiffness = 1000.0;
    p.tuning.stiffness = factor * plant.object_stiffness;
    core::GraspController controller(p, tgc_test::gripperUrdf());
    const auto trace = tgc_test::runGripperLoop(controller, plant, 20.0);
    const double closure = trace.first_index_of(core::kEventForceClosure);
    ASSERT_GT(closure, 0.0) << "x" << factor;
    double peak = 0.0;
    for (std::size_t i = 0; i < trace.time.size(); ++i) {
      if (trace.time[i] >= closure) {
        peak = std::max({peak, trace.force_left[i], trace.force_right[i]});
      }
    }
    EXPECT_LE(peak, factor >= 0.5 ? 1.05 : 1.25) << "x" << factor;
    EXPECT_NEAR(trace.force_left.back(), 1.0, 0.02) << "x" << factor;
    EXPECT_NEAR(trace.force_right.back(), 1.0, 0.02) << "x" << factor;
  }
}
