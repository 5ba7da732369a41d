// First touch by sequential change detection: a one-sided CUSUM on the force samples, tuned
// from the sensor's noise and a false-alarm budget rather than by hand.
#pragma once

namespace tactile_grasp_controller::core {

// Page's one-sided CUSUM for a rise in the mean of independent samples:
//   S_0 = 0, S_k = max(0, S_{k-1} + x_k - drift), alarm when S_k > threshold.
// A fixed threshold at f_theta sees one sample at a time; the CUSUM accumulates the evidence
// of a small persistent force, so it finds a 2-3 sigma push in a few samples while its false
// alarms stay at a chosen rate. Real-time safe.
class Cusum {
 public:
  void configure(double drift, double threshold) {
    drift_ = drift;
    threshold_ = threshold;
    statistic_ = 0.0;
  }
  void reset() { statistic_ = 0.0; }
  // Takes one sample; true when the statistic is above the threshold (an alarm).
  bool update(double x) {
    statistic_ = statistic_ + x - drift_;
    if (statistic_ < 0.0) statistic_ = 0.0;
    return statistic_ > threshold_;
  }
  double statistic() const { return statistic_; }
  double drift() const { return drift_; }
  double threshold() const { return threshold_; }

 private:
  double drift_ = 0.0;
  double threshold_ = 0.0;
  double statistic_ = 0.0;
};

// Average run length, in samples, of the CUSUM above on samples of mean `mean` and standard
// deviation `sigma` (Gaussian), by Siegmund's approximation (D. Siegmund, Sequential Analysis,
// 1985, eq. 2.57): with d = (mean - drift) / sigma and b = threshold / sigma + 1.166,
//   ARL = (exp(-2 d b) + 2 d b - 1) / (2 d^2),   b^2 when d = 0.
// At mean 0 it is the mean time between false alarms; at a contact force, the detection delay.
double cusumAverageRunLength(double mean, double sigma, double drift, double threshold);

// A CUSUM designed from the calibrated noise: drift is half the smallest force to detect
// quickly (the optimal reference for that step), the threshold the one whose in-control
// average run length is rate * 3600 / false_alarms_per_hour samples.
struct CusumDesign {
  double drift = 0.0;          // N
  double threshold = 0.0;      // N
  double false_alarm_arl = 0;  // samples between false alarms on noise alone
  double delay = 0.0;          // samples, average detection delay for a step of min_force
};

// Throws std::invalid_argument unless sigma, min_force, rate and false_alarms_per_hour are
// finite and positive. Non-real-time (used at configuration).
CusumDesign designCusum(double sigma, double min_force, double rate, double false_alarms_per_hour);

}  // namespace tactile_grasp_controller::core
