#include "tactile_grasp_controller/core/contact_detector.h"

#include <cmath>
#include <limits>

namespace tactile_grasp_controller::core {
namespace {

bool sameStamp(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

}  // namespace

const char* toString(SampleRejection rejection) {
  switch (rejection) {
    case SampleRejection::kNone:
      return "none";
    case SampleRejection::kBadStamp:
      return "non-finite stamp";
    case SampleRejection::kFuture:
      return "stamped in the future";
    case SampleRejection::kBackwards:
      return "stamp going backwards";
    case SampleRejection::kTooOld:
      return "stamped too long ago";
  }
  return "unknown";
}

void ContactDetector::configure(const Config& config) {
  config_ = config;
  cusum_.configure(config.cusum_drift, config.cusum_threshold);
  last_seen_stamp_ = last_accepted_stamp_ = last_arrival_ = first_update_ = -1.0;
  status_ = ContactStatus{};
  reset();
}

void ContactDetector::reset() {
  // A new grasp forgets contact, never the sensor's history: a sample taken before the reset is
  // not new afterwards, and freshness goes on from the last arrival.
  status_.contact = false;
  status_.onset_stamp = std::numeric_limits<double>::quiet_NaN();
  status_.new_sample = false;
  above_count_ = 0;
  below_count_ = 0;
  cusum_.reset();
}

const ContactStatus& ContactDetector::update(double now, const TactileSample& sample) {
  if (first_update_ < 0.0) first_update_ = now;
  status_.new_sample = false;

  // stamp < 0: nothing was ever received.
  if (!sameStamp(sample.stamp, last_seen_stamp_) && !(sample.stamp < 0.0)) {
    last_seen_stamp_ = sample.stamp;
    SampleRejection rejection = SampleRejection::kNone;
    if (!std::isfinite(sample.stamp)) {
      rejection = SampleRejection::kBadStamp;
    } else if (sample.stamp > now + config_.max_stamp_skew) {
      rejection = SampleRejection::kFuture;
    } else if (sample.stamp <= last_accepted_stamp_) {
      rejection = SampleRejection::kBackwards;
    } else if (now - sample.stamp > config_.max_latency + config_.max_stamp_skew) {
      rejection = SampleRejection::kTooOld;
    }
    if (rejection != SampleRejection::kNone) {
      ++status_.rejected;
      status_.last_rejection = rejection;
    } else {
      last_accepted_stamp_ = sample.stamp;
      last_arrival_ = now;
      // A NaN is not a force: report it, count nothing, keep the last valid value.
      status_.invalid = !std::isfinite(sample.force);
      if (!status_.invalid) {
        status_.new_sample = true;
        status_.force = sample.force;
        status_.stamp = sample.stamp;
        if (sample.force > config_.noise_threshold) {
          if (above_count_ == 0) streak_start_ = sample.stamp;
          ++above_count_;
          below_count_ = 0;
        } else if (sample.force < config_.release_threshold) {
          ++below_count_;
          above_count_ = 0;
        } else {
          // Inside the hysteresis band: neither counts, both streaks end.
          above_count_ = 0;
          below_count_ = 0;
        }
        if (!status_.contact) {
          const bool cusum = config_.detection == ContactDetection::kCusum;
          if (cusum && cusum_.statistic() == 0.0) change_point_ = sample.stamp;
          if (cusum ? cusum_.update(sample.force) : above_count_ >= config_.contact_samples) {
            status_.contact = true;
            status_.onset_stamp = cusum ? change_point_ : streak_start_;
            below_count_ = 0;  // release needs release_samples low samples from now on
          }
        } else if (below_count_ >= config_.release_samples) {
          status_.contact = false;
          status_.onset_stamp = std::numeric_limits<double>::quiet_NaN();
          cusum_.reset();  // the next touch is new evidence
        }
      }
    }
  }

  // By arrival: before any accepted sample, the clock starts at the first update.
  const double reference = last_arrival_ < 0.0 ? first_update_ : last_arrival_;
  status_.stale = now - reference > config_.timeout;
  return status_;
}

}  // namespace tactile_grasp_controller::core
