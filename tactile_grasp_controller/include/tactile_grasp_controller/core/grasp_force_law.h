// The grasp-force PI law of eqs. (2)-(5):
//   dx_i = (f_goal_i - f_i) / k * n_i
//   u_i  = Kp dx_i + Ki * integral of dx_i since entering phase III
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
  // integral may grow this cycle (false for anti-windup and stale data). Returns dq.
  const Eigen::VectorXd& compute(const ForceControlTuning& tuning, const Eigen::VectorXd& forces,
                                 const Eigen::VectorXd& goals, const Eigen::MatrixXd& normals,
                                 const Eigen::MatrixXd& jacobian,
                                 const std::vector<std::uint8_t>& active_sensor,
                                 const std::vector<std::uint8_t>& active_joint,
                                 const std::vector<std::uint8_t>& integrate, double dt);

  // Last cycle's terms, stacked 3 per sensor (m).
  const Eigen::VectorXd& positionError() const { return dx_; }
  const Eigen::VectorXd& integral() const { return integral_; }
  const Eigen::VectorXd& control() const { return u_; }
  const Eigen::VectorXd& deltaQ() const { return dq_; }

 private:
  double damping_ = 1e-3;
  Eigen::VectorXd dx_, integral_, u_, dq_, jtu_;
  Eigen::MatrixXd ja_, jtj_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

}  // namespace tactile_grasp_controller::core
