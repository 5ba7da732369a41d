#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tactile_grasp_controller/core/stiffness_estimator.h"

namespace core = tactile_grasp_controller::core;

namespace {

core::StiffnessEstimator::Config config(double memory_samples = 100.0) {
  core::StiffnessEstimator::Config c;
  c.floor = 100.0;
  c.ceiling = 25000.0;
  c.forgetting = std::exp(-1.0 / memory_samples);
  c.min_excitation = 5e-5;  // the shipped configuration's
  return c;
}

}  // namespace

// A squeeze ramp of 2 mm (a grasp's rise from touch to 2 N) with the calibrated noise and an
// unknown offset: the estimate finds k within 5 % from a prior five times too high or too low.
TEST(StiffnessEstimator, FindsTheStiffnessFromANoisyRampWhateverThePrior) {
  for (double truth : {1000.0, 2500.0}) {
    for (double prior : {0.2 * truth, 5.0 * truth}) {
      core::StiffnessEstimator estimator;
      estimator.configure(config());
      estimator.reset(prior);
      std::mt19937 rng(3);
      std::normal_distribution<double> noise(0.0, 1.5 * 0.045);
      for (int i = 0; i <= 100; ++i) {
        const double x = 2e-3 * i / 100.0;
        estimator.update(x, 0.3 + truth * x + noise(rng));
      }
      EXPECT_NEAR(estimator.estimate(), truth, 0.05 * truth) << truth << " from " << prior;
    }
  }
}

// Held still (the squeeze moves by less than min_excitation), noise carries no information on
// k: the estimate stays where it was, however long, instead of walking with the noise.
TEST(StiffnessEstimator, HoldsItsEstimateWhileTheSqueezeDoesNotMove) {
  core::StiffnessEstimator estimator;
  estimator.configure(config());
  estimator.reset(1000.0);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.045);
  std::normal_distribution<double> wobble(0.0, 2e-5);  // 20 um: the servo's jitter in HOLD
  for (int i = 0; i < 100000; ++i) {
    const double x = 1e-3 + wobble(rng);
    estimator.update(x, 1.0 + noise(rng));
    ASSERT_EQ(estimator.estimate(), 1000.0) << i;
  }
  EXPECT_FALSE(estimator.learning());
  EXPECT_LT(estimator.excitation(), 5e-5);
}

// Excited again after a stiffer object (forgetting): the estimate follows within a few
// memory lengths.
TEST(StiffnessEstimator, ForgetsAnOldStiffness) {
  core::StiffnessEstimator estimator;
  estimator.configure(config(100.0));
  estimator.reset(1000.0);
  for (int i = 0; i < 1000; ++i) {
    const double x = 1e-3 * std::sin(0.05 * i);
    estimator.update(x, (i < 500 ? 1000.0 : 3000.0) * x);
  }
  EXPECT_NEAR(estimator.estimate(), 3000.0, 30.0);
}

// Bounded: data that say k = 20 N/m or 1e6 N/m give the floor and the ceiling, and a
// non-finite sample changes nothing.
TEST(StiffnessEstimator, IsClampedToItsFloorAndCeilingAndIgnoresNonFiniteSamples) {
  for (double truth : {20.0, 1.0e6}) {
    core::StiffnessEstimator estimator;
    estimator.configure(config());
    estimator.reset(1000.0);
    for (int i = 0; i <= 100; ++i) {
      const double x = 2e-3 * i / 100.0;
      estimator.update(x, truth * x);
    }
    EXPECT_EQ(estimator.estimate(), truth < 100.0 ? 100.0 : 25000.0);
    const double before = estimator.estimate();
    estimator.update(std::numeric_limits<double>::quiet_NaN(), 1.0);
    estimator.update(1e-3, std::numeric_limits<double>::infinity());
    EXPECT_EQ(estimator.estimate(), before);
  }
  core::StiffnessEstimator estimator;
  estimator.configure(config());
  estimator.reset(50.0);  // a prior below the floor starts at the floor
  EXPECT_EQ(estimator.estimate(), 100.0);
}

// restart() forgets the data (a new squeeze reference) but keeps what was learnt.
TEST(StiffnessEstimator, RestartKeepsTheEstimate) {
  core::StiffnessEstimator estimator;
  estimator.configure(config());
  estimator.reset(1000.0);
  for (int i = 0; i <= 100; ++i) estimator.update(2e-5 * i, 2000.0 * 2e-5 * i);
  ASSERT_NEAR(estimator.estimate(), 2000.0, 1.0);
  estimator.restart();
  EXPECT_NEAR(estimator.estimate(), 2000.0, 1.0);
  EXPECT_EQ(estimator.excitation(), 0.0);
  estimator.reset(1000.0);
  EXPECT_EQ(estimator.estimate(), 1000.0);
}
