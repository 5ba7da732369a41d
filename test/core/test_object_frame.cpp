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
