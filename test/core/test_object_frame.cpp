#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tactile_grasp_controller/core/object_frame.h"

namespace core = tactile_grasp_controller::core;

namespace {

core::ObjectFrame frame(double kp, double ki, double bound = 0.01) {
  core::ObjectFrame f;
  f.configure({kp, ki, bound});
  return f;
}

}  // namespace

// The PI law on the centroid's offset: the proportional term at once, the integral term
// growing with the offset's time integral.
TEST(ObjectFrame, TranslatesTheContactsBackTowardsWhereTheObjectWas) {
  auto f = frame(0.5, 2.0);
  f.start(Eigen::Vector3d(0.0, 0.010, 0.0));
  const Eigen::Vector3d pushed(0.0, 0.011, 0.0);  // 1 mm towards +y
  Eigen::Vector3d t = f.update(pushed, 0.001);
  EXPECT_NEAR(t.y(), -0.5e-3 - 2.0 * 1e-3 * 0.001, 1e-12);
  for (int i = 0; i < 999; ++i) t = f.update(pushed, 0.001);
  EXPECT_NEAR(t.y(), -0.5e-3 - 2.0 * 1e-3 * 1.0, 1e-9);  // after 1 s
  EXPECT_EQ(t.x(), 0.0);
  EXPECT_EQ(t.z(), 0.0);
}

// Anti-windup: the integral term stops at max_offset; a non-finite centroid keeps the last
// translation instead of commanding NaN.
TEST(ObjectFrame, IsBoundedAndIgnoresNonFiniteInput) {
  auto f = frame(0.0, 2.0, 0.002);
  f.start(Eigen::Vector3d::Zero());
  for (int i = 0; i < 100000; ++i) f.update(Eigen::Vector3d(0.05, 0.0, 0.0), 0.001);
  EXPECT_NEAR(f.translation().x(), -0.002, 1e-12);
  const Eigen::Vector3d before = f.translation();
  f.update(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()), 0.001);
  f.update(Eigen::Vector3d::Zero(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(f.translation(), before);
}

// Starting with the law's current translation (HOLD chosen at run time) and retargeting (more
// contacts) keep the translation: no step.
TEST(ObjectFrame, StartsAndRetargetsWithoutAStep) {
  auto f = frame(0.5, 2.0);
  const Eigen::Vector3d already(0.0, 0.003, 0.0);
  f.start(Eigen::Vector3d(0.0, 0.01, 0.0), already);
  EXPECT_NEAR((f.update(Eigen::Vector3d(0.0, 0.01, 0.0), 0.001) - already).norm(), 0.0, 1e-12);
  f.update(Eigen::Vector3d(0.0, 0.012, 0.0), 0.001);
  const Eigen::Vector3d held = f.translation();
  f.retarget(Eigen::Vector3d(0.0, 0.02, 0.0));
  const Eigen::Vector3d after = f.update(Eigen::Vector3d(0.0, 0.02, 0.0), 0.001);
  EXPECT_NEAR(after.y(), held.y(), 1e-12);
  EXPECT_NEAR(f.target().y(), 0.02, 1e-15);
}

// drift_tolerance: the target follows the forces' balance at balance_rate, against the shift
// unequal forces would give the object, and no further than the tolerance from where it was.
TEST(ObjectFrame, RebalancesWithinItsTolerance) {
  core::ObjectFrame f;
  f.configure({0.5, 2.0, 0.01, 1.0, 0.0005});
  f.start(Eigen::Vector3d::Zero());
  f.rebalance(Eigen::Vector3d(0.0, 1e-4, 0.0), 0.1);
  EXPECT_NEAR(f.target().y(), -1e-5, 1e-15);
  for (int i = 0; i < 10000; ++i) f.rebalance(Eigen::Vector3d(0.0, 1e-4, 0.0), 0.1);
  EXPECT_NEAR(f.target().norm(), 0.0005, 1e-12);
  EXPECT_EQ(f.anchor(), Eigen::Vector3d::Zero());
  core::ObjectFrame exact;  // the default tolerance 0: held exactly
  exact.configure({0.5, 2.0, 0.01, 1.0, 0.0});
  exact.start(Eigen::Vector3d::Zero());
  exact.rebalance(Eigen::Vector3d(0.0, 1e-3, 0.0), 1.0);
  EXPECT_EQ(exact.target(), Eigen::Vector3d::Zero());
}
