// The CUSUM of contact_detection: cusum against its theory (Siegmund's approximation), and the
// false contacts of the controller's own detector over ten simulated hours of sensor noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "tactile_grasp_controller/core/contact_detector.h"
#include "tactile_grasp_controller/core/cusum.h"
#include "tactile_grasp_controller/core/grasp_controller.h"
#include "test_support.h"

namespace core = tactile_grasp_controller::core;

namespace {

constexpr double kSigma = 0.045;  // N, the calibrated world's noise (Table I's level)

// Mean number of samples from a restart to an alarm, over `alarms` alarms, on N(mean, sigma).
double meanRunLength(const core::Cusum& design, double mean, int alarms, std::uint32_t seed) {
  core::Cusum cusum = design;
  cusum.reset();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(mean, kSigma);
  double samples = 0.0;
  for (int a = 0; a < alarms; ++a) {
    for (;;) {
      samples += 1.0;
      if (cusum.update(noise(rng))) break;
    }
    cusum.reset();
  }
  return samples / alarms;
}

// Contact onsets of the controller's detector on `hours` of noise at `rate`.
int falseContacts(const core::GraspParameters& p, double hours, std::uint32_t seed) {
  core::ContactDetector detector;
  detector.configure(core::contactDetectorConfig(p));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, kSigma);
  const auto samples = static_cast<long>(hours * 3600.0 * p.sensor_rate);
  int onsets = 0;
  for (long i = 0; i < samples; ++i) {
    const double t = static_cast<double>(i) / p.sensor_rate;
    if (detector.update(t, {noise(rng), t}).contact) {
      ++onsets;
      detector.reset();
    }
  }
  return onsets;
}

}  // namespace

TEST(Cusum, StatisticIsPagesRecursion) {
  core::Cusum cusum;
  cusum.configure(0.05, 0.2);
  EXPECT_FALSE(cusum.update(0.02));  // below the drift: stays at 0
  EXPECT_DOUBLE_EQ(cusum.statistic(), 0.0);
  EXPECT_FALSE(cusum.update(0.15));
  EXPECT_NEAR(cusum.statistic(), 0.10, 1e-12);
  EXPECT_FALSE(cusum.update(0.15));
  EXPECT_NEAR(cusum.statistic(), 0.20, 1e-12);  // at the threshold: not above it
  EXPECT_TRUE(cusum.update(0.06));
  cusum.reset();
  EXPECT_DOUBLE_EQ(cusum.statistic(), 0.0);
}

TEST(Cusum, DesignMeetsTheRequestedFalseAlarmRate) {
  const auto design = core::designCusum(kSigma, 0.1, 100.0, 0.05);
  EXPECT_DOUBLE_EQ(design.drift, 0.05);
  EXPECT_NEAR(design.false_alarm_arl / (100.0 * 3600.0 / 0.05), 1.0, 1e-6);
  // A tighter budget needs a higher threshold and a longer delay.
  const auto tighter = core::designCusum(kSigma, 0.1, 100.0, 0.005);
  EXPECT_GT(tighter.threshold, design.threshold);
  EXPECT_GT(tighter.delay, design.delay);
  // The estimate, 2 ln(ARL) sigma^2 / delta^2, is the delay's order of magnitude.
  const double rough = 2.0 * std::log(design.false_alarm_arl) * kSigma * kSigma / (0.1 * 0.1);
  EXPECT_GT(design.delay, 0.5 * rough);
  EXPECT_LT(design.delay, 2.0 * rough);
}

TEST(Cusum, DesignRejectsNonPositiveInputsNamingThem) {
  EXPECT_THROW(core::designCusum(0.0, 0.1, 100.0, 0.1), std::invalid_argument);
  EXPECT_THROW(core::designCusum(kSigma, -0.1, 100.0, 0.1), std::invalid_argument);
  EXPECT_THROW(core::designCusum(kSigma, 0.1, NAN, 0.1), std::invalid_argument);
  try {
    core::designCusum(kSigma, 0.1, 100.0, 0.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("false_alarms_per_hour"), std::string::npos);
  }
}

// Measured against the theory: the mean time between false alarms on white Gaussian noise
// and the detection delay of a step, each within 10 % of Siegmund's approximation.
TEST(Cusum, RunLengthsAgreeWithSiegmundsApproximation) {
  // A budget of 18 alarms per hour at 100 Hz: 20000 samples between alarms, so that some
  // ten million samples hold enough alarms to measure the mean (standard error 3 %).
  const auto design = core::designCusum(kSigma, 0.1, 100.0, 18.0);
  core::Cusum cusum;
  cusum.configure(design.drift, design.threshold);
  const double in_control = meanRunLength(cusum, 0.0, 1000, 7);
  EXPECT_NEAR(in_control / design.false_alarm_arl, 1.0, 0.10)
      << in_control << " samples against " << design.false_alarm_arl;
  // Steps found in several samples (the approximation is continuous: a delay of about one
  // sample, a step of many sigma, is outside it).
  for (double step : {0.1, 0.15}) {
    const double delay = meanRunLength(cusum, step, 5000, 11);
    const double theory = core::cusumAverageRunLength(step, kSigma, design.drift, design.threshold);
    EXPECT_NEAR(delay / theory, 1.0, 0.10) << step << " N: " << delay << " against " << theory;
  }
}

// The target: at most one false contact in ten hours of noise per sensor, at the
// shipped design and at the U6's 178 Hz; the paper's fixed threshold on the same noise.
TEST(Cusum, ShippedDesignHasAtMostOneFalseContactInTenHours) {
  auto p = tgc_test::gripperParameters();
  p.contact_detection = core::ContactDetection::kCusum;
  p.noise_sigma = kSigma;
  for (double rate : {100.0, 178.0}) {
    p.sensor_rate = rate;
    for (std::uint32_t sensor = 0; sensor < 2; ++sensor) {
      EXPECT_LE(falseContacts(p, 10.0, 100 + sensor), 1) << rate << " Hz, sensor " << sensor;
    }
  }
  // f_theta 0.21 N is 4.7 sigma: 1.4e-6 per sample, about 5 false contacts in 10 h at 100 Hz.
  p.contact_detection = core::ContactDetection::kThreshold;
  p.sensor_rate = 100.0;
  const int threshold = falseContacts(p, 10.0, 100);
  EXPECT_GE(threshold, 2);
  EXPECT_LE(threshold, 12);
}

TEST(ContactDetectorCusum, FindsALightPushTheThresholdMisses) {
  auto p = tgc_test::gripperParameters();
  p.contact_detection = core::ContactDetection::kCusum;
  const auto design =
      core::designCusum(p.noise_sigma, p.contact_min_force, p.sensor_rate, p.false_alarms_per_hour);
  core::ContactDetector cusum;
  cusum.configure(core::contactDetectorConfig(p));
  p.contact_detection = core::ContactDetection::kThreshold;
  core::ContactDetector threshold;
  threshold.configure(core::contactDetectorConfig(p));
  // 0.12 N, the tape roll's sliding friction, below f_theta 0.21 N: found after
  // ceil(threshold / (0.12 - drift)) samples by the CUSUM, never by the threshold.
  const int expected = static_cast<int>(std::ceil(design.threshold / (0.12 - design.drift)));
  int found = -1;
  for (int i = 1; i <= 50; ++i) {
    const double t = 0.01 * i;
    EXPECT_FALSE(threshold.update(t, {0.12, t}).contact);
    if (cusum.update(t, {0.12, t}).contact && found < 0) found = i;
  }
  EXPECT_EQ(found, expected);
  // Released as before (release_samples below release_threshold), and the evidence restarts.
  double t = 0.5;
  for (int i = 0; i < p.release_samples; ++i) {
    t += 0.01;
    cusum.update(t, {0.0, t});
  }
  EXPECT_FALSE(cusum.status().contact);
  for (int i = 1; i < expected; ++i) {
    t += 0.01;
    EXPECT_FALSE(cusum.update(t, {0.12, t}).contact) << i;
  }
  t += 0.01;
  EXPECT_TRUE(cusum.update(t, {0.12, t}).contact);
}

// An alarm on samples below release_threshold (allowed by the detector's own configuration,
// refused by the grasp parameters' validation) does not release the contact on the next
// sample: the release count starts at the contact.
TEST(ContactDetectorCusum, ReleaseCountsOnlyFromTheContactOn) {
  core::ContactDetector detector;
  core::ContactDetector::Config config;
  config.detection = core::ContactDetection::kCusum;
  config.cusum_drift = 0.02;
  config.cusum_threshold = 0.1;
  config.release_threshold = 0.05;
  config.release_samples = 3;
  detector.configure(config);
  int i = 0;
  auto next = [&](double force) {
    ++i;
    return detector.update(0.01 * i, {force, 0.01 * i}).contact;
  };
  while (!next(0.04)) ASSERT_LT(i, 20);  // 0.02 N of evidence a sample, every sample "low"
  EXPECT_TRUE(next(0.04));
  EXPECT_TRUE(next(0.04));
  EXPECT_FALSE(next(0.04));  // the third low sample after the contact releases it
}

TEST(CusumParameters, NeedTwiceTheReleaseThresholdAsTheSmallestForce) {
  auto p = tgc_test::gripperParameters();
  p.contact_min_force = 0.08;  // drift 0.04 N, below the 0.05 N release threshold
  const auto errors = core::validate(p);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].field, "contact_min_force");
  EXPECT_NE(errors[0].message.find("twice release_threshold"), std::string::npos);
}
