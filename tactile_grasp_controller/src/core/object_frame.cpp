#include "tactile_grasp_controller/core/object_frame.h"

#include <cmath>

namespace tactile_grasp_controller::core {

void ObjectFrame::start(const Eigen::Vector3d& centroid, const Eigen::Vector3d& translation) {
  target_ = anchor_ = centroid;
  translation_ = translation.allFinite() ? translation : Eigen::Vector3d::Zero();
  retarget(centroid);
}

void ObjectFrame::retarget(const Eigen::Vector3d& centroid) {
  target_ = anchor_ = centroid;
  // At zero error the translation is the integral term's alone.
  integral_ =
      config_.ki > 0.0 ? Eigen::Vector3d(translation_ / config_.ki) : Eigen::Vector3d::Zero();
}

void ObjectFrame::rebalance(const Eigen::Vector3d& imbalance, double dt) {
  if (!imbalance.allFinite() || !std::isfinite(dt)) return;
  target_ -= config_.balance_rate * dt * imbalance;
  const Eigen::Vector3d away = target_ - anchor_;
  const double distance = away.norm();
  if (distance > config_.tolerance) {
    target_ = anchor_ + (distance > 0.0 ? Eigen::Vector3d(away * (config_.tolerance / distance))
                                        : Eigen::Vector3d::Zero());
  }
}

const Eigen::Vector3d& ObjectFrame::update(const Eigen::Vector3d& centroid, double dt) {
  if (!centroid.allFinite() || !std::isfinite(dt)) return translation_;  // keep the last
  const Eigen::Vector3d error = target_ - centroid;
  // The integral term ki * integral stays within max_offset.
  const double bound = config_.ki > 0.0 ? config_.max_offset / config_.ki : 0.0;
  integral_ = (integral_ + error * dt).cwiseMax(-bound).cwiseMin(bound);
  translation_ = config_.kp * error + config_.ki * integral_;
  return translation_;
}

}  // namespace tactile_grasp_controller::core
