#include "tactile_grasp_controller/core/stiffness_estimator.h"

#include <algorithm>
#include <cmath>

namespace tactile_grasp_controller::core {

void StiffnessEstimator::reset(double prior) {
  estimate_ = std::clamp(prior, config_.floor, config_.ceiling);
  restart();
}

void StiffnessEstimator::restart() { weight_ = mean_x_ = mean_f_ = c_xx_ = c_xf_ = 0.0; }

double StiffnessEstimator::excitation() const {
  return weight_ > 0.0 ? std::sqrt(std::max(0.0, c_xx_ / weight_)) : 0.0;
}

double StiffnessEstimator::update(double squeeze, double force) {
  if (!std::isfinite(squeeze) || !std::isfinite(force)) return estimate_;
  const double lambda = config_.forgetting;
  weight_ = lambda * weight_ + 1.0;
  const double dx = squeeze - mean_x_;
  mean_x_ += dx / weight_;
  mean_f_ += (force - mean_f_) / weight_;
  c_xx_ = lambda * c_xx_ + dx * (squeeze - mean_x_);
  c_xf_ = lambda * c_xf_ + dx * (force - mean_f_);
  if (learning() && c_xx_ > 0.0) {
    estimate_ = std::clamp(c_xf_ / c_xx_, config_.floor, config_.ceiling);
  }
  return estimate_;
}

}  // namespace tactile_grasp_controller::core
