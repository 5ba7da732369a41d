// Force-closure evaluation of a set of contacts (Murray, Li & Sastry; the paper, sec. III-A),
// in the control cycle: ForceClosureSolver allocates only when it is constructed.
#pragma once

#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cstddef>
#include <vector>

#include "tactile_grasp_controller/core/max_min_program.h"
#include "tactile_grasp_controller/core/phase.h"

namespace tactile_grasp_controller::core {

// One contact, in a common frame: where it is and the normal pointing into the object.
struct Contact {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

struct FrictionModel {
  ContactModel contact_model = ContactModel::kSoftFinger;
  double mu = 0.3;            // 1, tangential Coulomb coefficient
  double mu_torsion = 0.005;  // m, |f_tau| <= mu_torsion f_z (soft finger only)
  int cone_edges = 8;         // sides of the pyramid inscribed in each friction cone
};

struct ForceClosureResult {
  bool force_closure = false;
  bool surjective = false;  // rank(G) == 6
  int rank = 0;
  // Largest slack d such that an internal force (G f = 0) with mean normal force 1 keeps
  // every linearised cone constraint, and every normal force, at least d inside. Positive
  // means a strictly internal force exists. Dimensionless (torsion measured in units of the
  // grasp's size). 0 when G is not surjective or the programme is infeasible.
  double margin = 0.0;
  // False only when the linear programme gave no proof within its iteration limit or failed
  // numerically (too many contacts, non-finite data): closure is then reported false.
  bool solved = true;
  int iterations = 0;  // simplex pivots
};

// The grasp matrix of eq. (1), 6 x (k n), with k = 4 for soft fingers and 3 for point
// contacts; the object frame O is at the centroid of the contacts, axes of the common frame;
// torque rows are divided by the grasp's size (largest contact distance from O) so that G is
// dimensionless, and the torsion component is f_tau / size accordingly.
Eigen::MatrixXd graspMatrix(const std::vector<Contact>& contacts, ContactModel model);

// The grasp's size, G's unit of length: the largest distance of a contact from the contacts'
// centroid (1 m when they coincide). Torsion bounds are divided by it.
double graspSize(const std::vector<Contact>& contacts);

// Force closure iff G is surjective and a strictly internal force exists inside the friction
// cones (the cones linearised as inscribed pyramids, which is conservative). The internal
// forces are parametrised over the null space of [G; 1_z^T] (Householder QR), which turns the
// linear programme into a MaxMinProgram of at most 25 variables.
class ForceClosureSolver {
 public:
  static constexpr std::size_t kMaxContacts = 8;

  // Non-real-time: sizes every buffer for kMaxContacts contacts of this friction model.
  // Throws std::invalid_argument for fewer than 3 cone edges.
  explicit ForceClosureSolver(const FrictionModel& friction);

  // Real-time: allocates nothing; at most MaxMinProgram::kMaxIterations pivots. More than
  // kMaxContacts contacts give an unsolved result (no closure).
  const ForceClosureResult& evaluate(const Contact* contacts, std::size_t count);

  // The internal force of the last solved evaluation that attains the margin: k n components
  // (f_x, f_y, f_z[, f_tau / size] per contact, in its contact frame), mean f_z 1. Empty when
  // G was not surjective or nothing was solved.
  auto internalForce() const { return force_.head(force_size_); }

  const FrictionModel& friction() const { return friction_; }

 private:
  static constexpr int kMaxForces = 4 * static_cast<int>(kMaxContacts);
  using TransposedConstraints =
      Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::ColMajor, kMaxForces, 7>;

  FrictionModel friction_;
  std::vector<double> edge_cos_, edge_sin_;
  TransposedConstraints constraints_t_;  // [G^T 1_z], k n x 7
  Eigen::HouseholderQR<TransposedConstraints> qr_;
  Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::ColMajor, 6, 6> r_small_;  // < 7 forces
  Eigen::JacobiSVD<Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::ColMajor, 6, 6>> svd_small_;
  Eigen::Matrix<double, 6, 6> r_;
  Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxForces, kMaxForces> q_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxForces, 1> particular_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxForces, 1> force_;
  Eigen::Index force_size_ = 0;
  MaxMinProgram program_;
  ForceClosureResult result_;
};

// Non-real-time convenience: one evaluation with a solver of its own.
ForceClosureResult evaluateForceClosure(const std::vector<Contact>& contacts,
                                        const FrictionModel& friction);

}  // namespace tactile_grasp_controller::core
