#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tactile_grasp_controller/core/contact_detector.h"

using tactile_grasp_controller::core::ContactDetector;
using tactile_grasp_controller::core::TactileSample;

namespace {

ContactDetector make(int contact_samples = 1, int release_samples = 3) {
  ContactDetector detector;
  ContactDetector::Config config;
  config.noise_threshold = 0.21;
  config.release_threshold = 0.1;
  config.contact_samples = contact_samples;
  config.release_samples = release_samples;
  config.timeout = 0.1;
  detector.configure(config);
  return detector;
}

}  // namespace

TEST(ContactDetector, OneSampleAboveThresholdIsContactByDefault) {
  auto detector = make();
  EXPECT_FALSE(detector.update(0.000, {0.20, 0.000}).contact);
  EXPECT_TRUE(detector.update(0.010, {0.22, 0.010}).contact);
}

TEST(ContactDetector, ThresholdItselfIsNotContact) {
  auto detector = make();
  EXPECT_FALSE(detector.update(0.0, {0.21, 0.0}).contact);
}

TEST(ContactDetector, NeedsConsecutiveNewSamples) {
  auto detector = make(3);
  EXPECT_FALSE(detector.update(0.00, {0.3, 0.00}).contact);
  EXPECT_FALSE(detector.update(0.01, {0.3, 0.01}).contact);
  EXPECT_FALSE(detector.update(0.02, {0.15, 0.02}).contact);  // streak broken
  EXPECT_FALSE(detector.update(0.03, {0.3, 0.03}).contact);
  EXPECT_FALSE(detector.update(0.04, {0.3, 0.04}).contact);
  EXPECT_TRUE(detector.update(0.05, {0.3, 0.05}).contact);
}

TEST(ContactDetector, RepeatedSampleCountsOnce) {
  auto detector = make(3);
  // The 1 kHz loop sees the same 100 Hz sample ten times: one count, not ten.
  for (int i = 0; i < 10; ++i) {
    const auto& status = detector.update(0.001 * i, {0.3, 0.0});
    EXPECT_FALSE(status.contact);
    EXPECT_EQ(status.new_sample, i == 0);
  }
  detector.update(0.010, {0.3, 0.010});
  EXPECT_TRUE(detector.update(0.020, {0.3, 0.020}).contact);
}

TEST(ContactDetector, ReleaseNeedsSamplesBelowTheLowerThreshold) {
  auto detector = make(1, 2);
  ASSERT_TRUE(detector.update(0.00, {0.5, 0.00}).contact);
  // Between the thresholds: hysteresis keeps the contact.
  for (int i = 1; i < 10; ++i) {
    EXPECT_TRUE(detector.update(0.01 * i, {0.15, 0.01 * i}).contact);
  }
  EXPECT_TRUE(detector.update(0.10, {0.05, 0.10}).contact);
  EXPECT_FALSE(detector.update(0.11, {0.05, 0.11}).contact);
}

TEST(ContactDetector, StaleWithoutNewSamples) {
  auto detector = make();
  EXPECT_FALSE(detector.update(0.00, {0.0, 0.00}).stale);
  EXPECT_FALSE(detector.update(0.10, {0.0, 0.00}).stale);  // exactly the timeout
  EXPECT_TRUE(detector.update(0.11, {0.0, 0.00}).stale);
  EXPECT_FALSE(detector.update(0.12, {0.0, 0.115}).stale);  // a new sample revives it
}

TEST(ContactDetector, StaleWhenNoSampleEverArrives) {
  auto detector = make();
  detector.update(5.0, {});  // default sample: never received
  EXPECT_FALSE(detector.status().stale);
  EXPECT_TRUE(detector.update(5.2, {}).stale);
}

TEST(ContactDetector, OldStampIsStaleEvenWhenJustDelivered) {
  auto detector = make();
  // A sample that spent 0.3 s in transport is as old as its stamp says.
  EXPECT_TRUE(detector.update(1.0, {0.5, 0.7}).stale);
}

TEST(ContactDetector, NanAndInfAreStaleAndNeverContact) {
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    auto detector = make();
    detector.update(0.00, {0.05, 0.00});
    const auto& status = detector.update(0.01, {bad, 0.01});
    EXPECT_TRUE(status.stale);
    EXPECT_FALSE(status.contact);
    EXPECT_DOUBLE_EQ(status.force, 0.05);                    // the last valid value is kept
    EXPECT_TRUE(detector.update(0.015, {bad, 0.01}).stale);  // and stays stale
    EXPECT_FALSE(detector.update(0.02, {0.05, 0.02}).stale);
  }
}

TEST(ContactDetector, ThresholdChangesAtRunTime) {
  auto detector = make();
  detector.setNoiseThreshold(0.5);
  EXPECT_FALSE(detector.update(0.00, {0.4, 0.00}).contact);
  EXPECT_TRUE(detector.update(0.01, {0.6, 0.01}).contact);
}

TEST(ContactDetector, ResetForgetsContactButNotTheLastStamp) {
  auto detector = make();
  ASSERT_TRUE(detector.update(0.00, {0.5, 0.00}).contact);
  detector.reset();
  EXPECT_FALSE(detector.update(0.001, {0.5, 0.00}).contact);  // same sample is not new
  EXPECT_TRUE(detector.update(0.01, {0.5, 0.01}).contact);
}
