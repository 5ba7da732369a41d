// Online estimation of the object's stiffness k of eq. (3), so that a misjudged k cannot make
// the force loop ring (k too low: loop gain too high) or crawl (k too high).
#pragma once

namespace tactile_grasp_controller::core {

// Recursive least squares with exponential forgetting on Hooke's law with an offset,
//   f = k x + b,
// f a force sample and x the squeeze at the sample's stamp. With two parameters the RLS
// solution is kept in closed form, as the forgetting-weighted means of x and f and the
// centred (co)variances (a weighted Welford update: no cancellation at millimetre squeezes):
//   k = C_xf / C_xx.
// Bounded three ways: the estimate only moves while the squeeze's weighted standard deviation
// is at least `min_excitation` (a force held still carries no information on k, and noise
// alone must not walk the estimate), it is clamped to [floor, ceiling], and with nothing
// learnt it stays at its prior (the configured k). Real-time safe.
class StiffnessEstimator {
 public:
  struct Config {
    double floor = 1.0;              // N/m
    double ceiling = 1.0e7;          // N/m
    double forgetting = 0.99;        // 1 per sample: the weight of the past, in (0, 1]
    double min_excitation = 1.0e-4;  // m, weighted sd of the squeeze needed to learn
  };

  void configure(const Config& config) { config_ = config; }
  // Forgets everything: the estimate is `prior` (clamped) until the data say otherwise.
  void reset(double prior);
  // Forgets the data but keeps the estimate (a new reference for the squeeze).
  void restart();
  // One sample. Returns the estimate.
  double update(double squeeze, double force);

  double estimate() const { return estimate_; }
  // m, the weighted standard deviation of the squeeze in the data.
  double excitation() const;
  bool learning() const { return excitation() >= config_.min_excitation; }

 private:
  Config config_;
  double estimate_ = 1000.0;
  double weight_ = 0.0, mean_x_ = 0.0, mean_f_ = 0.0, c_xx_ = 0.0, c_xf_ = 0.0;
};

}  // namespace tactile_grasp_controller::core
