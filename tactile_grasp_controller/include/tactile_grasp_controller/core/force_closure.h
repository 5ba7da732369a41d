// Force-closure evaluation of a set of contacts (Murray, Li & Sastry; the paper, sec. III-A).
// Non-real-time: it builds and solves a linear programme with COIN-OR CLP, which allocates.
// The real-time loop reaches it only through AsyncForceClosure.
#pragma once

#include <Eigen/Core>
#include <vector>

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
};

// The grasp matrix of eq. (1), 6 x (k n), with k = 4 for soft fingers and 3 for point
// contacts; the object frame O is at the centroid of the contacts, axes of the common frame;
// torque rows are divided by the grasp's size (largest contact distance from O) so that G is
// dimensionless, and the torsion component is f_tau / size accordingly.
Eigen::MatrixXd graspMatrix(const std::vector<Contact>& contacts, ContactModel model);

// Force closure iff G is surjective and a strictly internal force exists inside the friction
// cones (the cones linearised as inscribed pyramids, which is conservative).
ForceClosureResult evaluateForceClosure(const std::vector<Contact>& contacts,
                                        const FrictionModel& friction);

}  // namespace tactile_grasp_controller::core
