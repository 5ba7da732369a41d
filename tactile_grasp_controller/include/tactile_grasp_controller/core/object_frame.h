// Drift compensation (the paper's section III-C leaves it to future work): a virtual object
// frame at the centroid of the phase-III contacts, held where it was at force closure.
#pragma once

#include <Eigen/Core>

namespace tactile_grasp_controller::core {

// The force law of eqs. (2)-(5) controls each contact's normal force, so a push on the
// object moves the whole grasp: both fingers give way together, and the integrals keep the
// new place. With the frame held, the law's common translation of the contacts (the mean of
// their motions) is replaced by this PI position law on the contacts' centroid:
//   t = kp e + ki * integral of e,   e = c_0 - c,
// c the centroid now (measured kinematics), c_0 at force closure. t moves every contact by the
// same vector, which leaves the squeeze, and so the forces, unchanged. The integral term is
// bounded (anti-windup) to `max_offset` per axis. Real-time safe.
class ObjectFrame {
 public:
  struct Config {
    double kp = 0.0;            // 1
    double ki = 0.0;            // 1/s
    double max_offset = 0.01;   // m, bound of the integral term per axis
    double balance_rate = 0.0;  // 1/s, how fast the target follows the forces' balance
    double tolerance = 0.0;     // m, how far the target may move from where it was taken
  };

  void configure(const Config& config) { config_ = config; }
  // The frame to hold: the object's position now; `translation` is the contacts' common
  // motion the law commands now, which the frame takes over (no step).
  void start(const Eigen::Vector3d& centroid,
             const Eigen::Vector3d& translation = Eigen::Vector3d::Zero());
  // Hold `centroid` from now on, keeping the translation (no step): the frame gained contacts.
  void retarget(const Eigen::Vector3d& centroid);
  // The target moved against `imbalance` (m: where unequal forces would shift the object) at
  // balance_rate, no further than `tolerance` from where the frame was taken: a slow push of
  // the object is followed a little, a quick one is resisted.
  void rebalance(const Eigen::Vector3d& imbalance, double dt);
  // One cycle: the translation of every contact that brings the centroid back (m).
  const Eigen::Vector3d& update(const Eigen::Vector3d& centroid, double dt);

  const Eigen::Vector3d& target() const { return target_; }
  const Eigen::Vector3d& anchor() const { return anchor_; }
  const Eigen::Vector3d& translation() const { return translation_; }

 private:
  Config config_;
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d anchor_ = Eigen::Vector3d::Zero();  // where the frame was taken
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_ = Eigen::Vector3d::Zero();
};

}  // namespace tactile_grasp_controller::core
