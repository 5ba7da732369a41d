#include "tactile_grasp_controller/core/grasp_force_law.h"

namespace tactile_grasp_controller::core {

void GraspForceLaw::configure(std::size_t sensors, std::size_t joints, double damping) {
  const auto rows = static_cast<Eigen::Index>(3 * sensors);
  const auto cols = static_cast<Eigen::Index>(joints);
  damping_ = damping;
  dx_ = Eigen::VectorXd::Zero(rows);
  integral_ = Eigen::VectorXd::Zero(rows);
  u_ = u_law_ = Eigen::VectorXd::Zero(rows);
  dq_ = Eigen::VectorXd::Zero(cols);
  jtu_ = Eigen::VectorXd::Zero(cols);
  ja_ = Eigen::MatrixXd::Zero(rows, cols);
  jtj_ = Eigen::MatrixXd::Zero(cols, cols);
  ldlt_ = Eigen::LDLT<Eigen::MatrixXd>(cols);
}

const Eigen::VectorXd& GraspForceLaw::compute(
    const ForceControlTuning& tuning, const Eigen::VectorXd& forces,
    const Eigen::VectorXd& proportional_forces, const Eigen::VectorXd& goals,
    const Eigen::MatrixXd& normals, const Eigen::MatrixXd& jacobian,
    const std::vector<std::uint8_t>& active_sensor, const std::vector<std::uint8_t>& active_joint,
    const std::vector<std::uint8_t>& integrate, double dt, const std::vector<std::uint8_t>* frame,
    const Eigen::Vector3d* translation) {
  const Eigen::Index sensors = forces.size();
  const bool held = frame != nullptr && translation != nullptr;
  for (Eigen::Index i = 0; i < sensors; ++i) {
    auto dx = dx_.segment<3>(3 * i);
    if (!active_sensor[i]) {
      dx.setZero();
      continue;
    }
    dx = (goals(i) - forces(i)) / tuning.stiffness * normals.col(i);  // eq. (3)
    if (integrate[i]) integral_.segment<3>(3 * i) += dx * dt;
  }
  if (held) {
    // The integral keeps no translation either: it would wind up against the held frame.
    // Every frame row moves alike (a faulty one too), so that the mean is zero afterwards.
    const Eigen::Vector3d mean = frameMean(integral_, *frame);
    for (Eigen::Index i = 0; i < sensors; ++i) {
      if ((*frame)[i]) integral_.segment<3>(3 * i) -= mean;
    }
  }
  for (Eigen::Index i = 0; i < sensors; ++i) {
    if (!active_sensor[i]) {
      // A held frame's faulty sensor keeps its last terms in the mean (no step for others).
      if (!held || !(*frame)[i]) u_law_.segment<3>(3 * i).setZero();
      continue;
    }
    const double proportional = (goals(i) - proportional_forces(i)) / tuning.stiffness;
    u_law_.segment<3>(3 * i) = tuning.kp * proportional * normals.col(i) +
                               tuning.ki * integral_.segment<3>(3 * i);  // eq. (4)
  }
  u_ = u_law_;
  if (held) {
    const Eigen::Vector3d shift = *translation - frameMean(u_law_, *frame);
    for (Eigen::Index i = 0; i < sensors; ++i) {
      if ((*frame)[i]) u_.segment<3>(3 * i) += shift;
    }
  }
  for (Eigen::Index i = 0; i < sensors; ++i) {
    if (!active_sensor[i]) u_.segment<3>(3 * i).setZero();  // its joints are not moved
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

void GraspForceLaw::absorbTranslation(const std::vector<std::uint8_t>& frame,
                                      const Eigen::Vector3d& translation, double ki) {
  if (!(ki > 0.0) || !translation.allFinite()) return;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (frame[i]) integral_.segment<3>(3 * static_cast<Eigen::Index>(i)) += translation / ki;
  }
}

Eigen::Vector3d GraspForceLaw::frameMean(const Eigen::VectorXd& stacked,
                                         const std::vector<std::uint8_t>& frame) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int count = 0;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (!frame[i]) continue;
    mean += stacked.segment<3>(3 * static_cast<Eigen::Index>(i));
    ++count;
  }
  return count > 0 ? Eigen::Vector3d(mean / count) : mean;
}

}  // namespace tactile_grasp_controller::core
