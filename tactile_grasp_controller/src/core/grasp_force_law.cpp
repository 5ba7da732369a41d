#include "tactile_grasp_controller/core/grasp_force_law.h"

namespace tactile_grasp_controller::core {

void GraspForceLaw::configure(std::size_t sensors, std::size_t joints, double damping) {
  const auto rows = static_cast<Eigen::Index>(3 * sensors);
  const auto cols = static_cast<Eigen::Index>(joints);
  damping_ = damping;
  dx_ = Eigen::VectorXd::Zero(rows);
  integral_ = Eigen::VectorXd::Zero(rows);
  u_ = Eigen::VectorXd::Zero(rows);
  dq_ = Eigen::VectorXd::Zero(cols);
  jtu_ = Eigen::VectorXd::Zero(cols);
  ja_ = Eigen::MatrixXd::Zero(rows, cols);
  jtj_ = Eigen::MatrixXd::Zero(cols, cols);
  ldlt_ = Eigen::LDLT<Eigen::MatrixXd>(cols);
}

const Eigen::VectorXd& GraspForceLaw::compute(
    const ForceControlTuning& tuning, const Eigen::VectorXd& forces, const Eigen::VectorXd& goals,
    const Eigen::MatrixXd& normals, const Eigen::MatrixXd& jacobian,
    const std::vector<std::uint8_t>& active_sensor, const std::vector<std::uint8_t>& active_joint,
    const std::vector<std::uint8_t>& integrate, double dt) {
  const Eigen::Index sensors = forces.size();
  for (Eigen::Index i = 0; i < sensors; ++i) {
    auto dx = dx_.segment<3>(3 * i);
    if (!active_sensor[i]) {
      dx.setZero();
      u_.segment<3>(3 * i).setZero();
      continue;
    }
    dx = (goals(i) - forces(i)) / tuning.stiffness * normals.col(i);  // eq. (3)
    if (integrate[i]) integral_.segment<3>(3 * i) += dx * dt;
    u_.segment<3>(3 * i) = tuning.kp * dx + tuning.ki * integral_.segment<3>(3 * i);  // eq. (4)
  }

  // J restricted to phase-III rows and columns; other joints get dq = 0.
  ja_ = jacobian;
  for (Eigen::Index i = 0; i < sensors; ++i) {
    if (!active_sensor[i]) ja_.middleRows<3>(3 * i).setZero();
  }
  for (Eigen::Index j = 0; j < ja_.cols(); ++j) {
    if (!active_joint[j]) ja_.col(j).setZero();
  }
  jtj_.noalias() = ja_.transpose() * ja_;
  jtj_.diagonal().array() += damping_ * damping_;
  jtu_.noalias() = ja_.transpose() * u_;
  ldlt_.compute(jtj_);
  dq_ = ldlt_.solve(jtu_);  // eq. (5)
  return dq_;
}

}  // namespace tactile_grasp_controller::core
