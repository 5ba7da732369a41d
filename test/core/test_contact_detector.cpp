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

TEST(ContactDetector, OldStampIsRejectedAndNeverCountsAsFresh) {
  auto detector = make();
  // A sample that spent 0.3 s in transport is as old as its stamp says: rejected, counted, and
  // the sensor goes stale once the timeout passes without an acceptable one.
  const auto& status = detector.update(1.0, {0.5, 0.7});
  EXPECT_FALSE(status.contact);
  EXPECT_EQ(status.rejected, 1u);
  EXPECT_EQ(status.last_rejection, tactile_grasp_controller::core::SampleRejection::kTooOld);
  EXPECT_TRUE(detector.update(1.11, {0.5, 0.7}).stale);
  EXPECT_EQ(detector.status().rejected, 1u);  // the same sample again is not counted again
}

TEST(ContactDetector, NanAndInfForcesAreInvalidNotStaleAndNeverContact) {
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    auto detector = make();
    detector.update(0.00, {0.05, 0.00});
    const auto& status = detector.update(0.01, {bad, 0.01});
    EXPECT_TRUE(status.invalid);
    EXPECT_FALSE(status.stale);
    EXPECT_FALSE(status.contact);
    EXPECT_DOUBLE_EQ(status.force, 0.05);                      // the last valid value is kept
    EXPECT_TRUE(detector.update(0.015, {bad, 0.01}).invalid);  // and stays invalid
    EXPECT_FALSE(detector.update(0.02, {0.05, 0.02}).invalid);
  }
}

TEST(ContactDetector, StaleByArrivalWhateverTheSendersClock) {
  using tactile_grasp_controller::core::SampleRejection;
  // The sender's clock is 0.5 s behind ours: with max_stamp_skew 0.6 every sample is taken and
  // freshness is judged by arrival, so it is never stale while samples keep coming.
  ContactDetector::Config config;
  config.timeout = 0.1;
  config.max_stamp_skew = 0.6;
  ContactDetector skewed;
  skewed.configure(config);
  for (int i = 0; i < 100; ++i) {
    const double now = 10.0 + 0.01 * i;
    EXPECT_FALSE(skewed.update(now, {0.0, now - 0.5}).stale) << i;
  }
  EXPECT_EQ(skewed.status().rejected, 0u);
  EXPECT_TRUE(skewed.update(11.2, {0.0, 10.99 - 0.5}).stale);  // then the samples stop
  // With the default skew (0.05 s) the same sender is rejected as too old, and said so.
  auto strict = make();
  strict.update(10.0, {0.0, 9.5});
  EXPECT_EQ(strict.status().last_rejection, SampleRejection::kTooOld);
  // Ahead by more than the skew: rejected as from the future.
  strict.update(10.01, {0.0, 10.2});
  EXPECT_EQ(strict.status().last_rejection, SampleRejection::kFuture);
  EXPECT_EQ(strict.status().rejected, 2u);
}

TEST(ContactDetector, StampsGoingBackwardsOrNotFiniteAreRejectedAndCounted) {
  using tactile_grasp_controller::core::SampleRejection;
  auto detector = make();
  detector.update(1.00, {0.0, 1.00});
  detector.update(1.01, {0.5, 0.98});  // older than the last accepted one
  EXPECT_EQ(detector.status().last_rejection, SampleRejection::kBackwards);
  EXPECT_FALSE(detector.status().contact);
  detector.update(1.02, {0.5, std::numeric_limits<double>::quiet_NaN()});
  detector.update(1.03, {0.5, std::numeric_limits<double>::quiet_NaN()});  // seen again: once
  EXPECT_EQ(detector.status().last_rejection, SampleRejection::kBadStamp);
  EXPECT_EQ(detector.status().rejected, 2u);
  EXPECT_TRUE(detector.update(1.04, {0.5, 1.035}).contact);  // a good one is taken again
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
