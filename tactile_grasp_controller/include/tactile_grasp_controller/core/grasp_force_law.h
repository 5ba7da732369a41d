// The grasp-force PI law of eqs. (2)-(5):
//   dx_i = (f_goal_i - f_i) / k * n_i
//   u_i  = Kp dx_i + Ki * integral of dx_i since entering phase III
//          (the proportional term may see a filtered force: its dx uses `proportional_forces`)
//   dq   = J^+ u, with J^+ the damped least-squares inverse J^T (J J^T + l^2 I)^-1
//          computed as (J^T J + l^2 I)^-1 J^T, joints x joints, which is the same matrix.
// Eq. (6) is applied by the caller: q_cmd = q_III + dq (see grasp_controller.h).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "tactile_grasp_controller/core/parameters.h"

namespace tactile_grasp_controller::core {

class GraspForceLaw {
 public:
  // Non-real-time: sizes every workspace.
  void configure(std::size_t sensors, std::size_t joints, double damping);

  // Real-time: zero the integral of one sensor (it enters phase III).
  void resetIntegral(std::size_t sensor) { integral_.segment<3>(3 * sensor).setZero(); }

  // Real-time. `active_sensor[i]` selects the rows of sensors in phase III,
  // `active_joint[j]` the columns of joints in phase III, `integrate[i]` whether sensor i's
  // integral may grow this cycle (false for anti-windup and stale data). `forces` feed the
  // integral, `proportional_forces` the proportional term (the same vector when unfiltered).
  // With `frame` and `translation` (drift compensation, object_frame.h), the common
  // translation of the motions of the `frame` sensors (their mean, in u and in the integral)
  // is replaced by `translation`, so that the law controls the squeeze and the translation
  // holds the object. A frame sensor that is not active (stale, invalid) keeps its last terms
  // in that mean, so that a fault changes nobody else's command by a step. Returns dq.
  const Eigen::VectorXd& compute(const ForceControlTuning& tuning, const Eigen::VectorXd& forces,
                                 const Eigen::VectorXd& proportional_forces,
                                 const Eigen::VectorXd& goals, const Eigen::MatrixXd& normals,
                                 const Eigen::MatrixXd& jacobian,
                                 const std::vector<std::uint8_t>& active_sensor,
                                 const std::vector<std::uint8_t>& active_joint,
                                 const std::vector<std::uint8_t>& integrate, double dt,
                                 const std::vector<std::uint8_t>* frame = nullptr,
                                 const Eigen::Vector3d* translation = nullptr);

  // Real-time: a held frame's translation handed back to the integrals of its rows (the frame
  // is let go while force control goes on), so that the command does not step.
  void absorbTranslation(const std::vector<std::uint8_t>& frame, const Eigen::Vector3d& translation,
                         double ki);

  // Last cycle's terms, stacked 3 per sensor (m).
  const Eigen::VectorXd& positionError() const { return dx_; }
  const Eigen::VectorXd& integral() const { return integral_; }
  const Eigen::VectorXd& control() const { return u_; }
  const Eigen::VectorXd& deltaQ() const { return dq_; }

 private:
  // The mean of the `frame` rows of `stacked`, taken out of the `apply` rows.
  static Eigen::Vector3d frameMean(const Eigen::VectorXd& stacked,
                                   const std::vector<std::uint8_t>& frame);

  double damping_ = 1e-3;
  Eigen::VectorXd dx_, integral_, u_, u_law_, dq_, jtu_;  // u_law_: u before the translation
  Eigen::MatrixXd ja_, jtj_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

}  // namespace tactile_grasp_controller::core
