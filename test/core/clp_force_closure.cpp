// The test oracle of ForceClosureSolver: the same linear programme, built row by row as the
// paper states it (no elimination of the equalities), solved by COIN-OR CLP's primal simplex.
#include "clp_force_closure.h"

#include <coin/ClpSimplex.hpp>

#include <Eigen/SVD>
#include <cmath>

namespace tgc_test {

using tactile_grasp_controller::core::ContactModel;
using tactile_grasp_controller::core::ForceClosureResult;
using tactile_grasp_controller::core::graspMatrix;

namespace {

constexpr double kPi = 3.14159265358979323846;

double graspSize(const std::vector<Contact>& contacts, const Eigen::Vector3d& centroid) {
  double size = 0.0;
  for (const auto& c : contacts) size = std::max(size, (c.position - centroid).norm());
  return size > 1e-9 ? size : 1.0;
}

Eigen::Vector3d centroidOf(const std::vector<Contact>& contacts) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& c : contacts) centroid += c.position;
  return contacts.empty() ? centroid : Eigen::Vector3d(centroid / contacts.size());
}

int wrenchesPerContact(ContactModel model) { return model == ContactModel::kSoftFinger ? 4 : 3; }

}  // namespace

ForceClosureResult clpForceClosure(const std::vector<Contact>& contacts,
                                   const FrictionModel& friction, ClpSettings settings) {
  const bool oracle = settings == ClpSettings::kOracle;
  ForceClosureResult result;
  if (contacts.empty()) return result;
  const Eigen::MatrixXd g = graspMatrix(contacts, friction.contact_model);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(g);
  svd.setThreshold(1e-9);
  result.rank = static_cast<int>(svd.rank());
  result.surjective = result.rank == 6;
  if (!result.surjective) return result;

  // Variables: the k n contact force components, then the slack d. Maximise d subject to
  //   G f = 0                                      (6 rows, internal force)
  //   mu cos(pi/m) f_z - (cos t_j f_x + sin t_j f_y) >= d   (m rows per contact)
  //   mu_tau' f_z -+ f_tau >= d                    (2 rows per soft-finger contact)
  //   f_z >= d                                     (1 row per contact)
  //   sum f_z = n                                  (scale: mean normal force 1)
  const int k = wrenchesPerContact(friction.contact_model);
  const int n = static_cast<int>(contacts.size());
  const int m = friction.cone_edges;
  const int cols = k * n + 1;
  const int d = k * n;
  const double size = graspSize(contacts, centroidOf(contacts));
  const double mu_inscribed = friction.mu * std::cos(kPi / m);
  const double mu_torsion = friction.mu_torsion / size;  // f_tau is scaled by the size in G

  const int rows = 6 + n * (m + 1 + (k == 4 ? 2 : 0)) + 1;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, cols);
  Eigen::VectorXd lower = Eigen::VectorXd::Zero(rows);
  Eigen::VectorXd upper = Eigen::VectorXd::Constant(rows, COIN_DBL_MAX);
  a.topLeftCorner(6, k * n) = g;
  upper.head<6>().setZero();
  int row = 6;
  for (int i = 0; i < n; ++i) {
    const int fx = k * i, fy = fx + 1, fz = fx + 2, ftau = fx + 3;
    for (int j = 0; j < m; ++j) {
      const double t = 2.0 * kPi * j / m;
      a(row, fz) = mu_inscribed;
      a(row, fx) = -std::cos(t);
      a(row, fy) = -std::sin(t);
      a(row, d) = -1.0;
      ++row;
    }
    if (k == 4) {
      for (const double sign : {1.0, -1.0}) {
        a(row, fz) = mu_torsion;
        a(row, ftau) = -sign;
        a(row, d) = -1.0;
        ++row;
      }
    }
    a(row, fz) = 1.0;
    a(row, d) = -1.0;
    ++row;
    a(rows - 1, fz) = 1.0;
  }
  lower(rows - 1) = upper(rows - 1) = n;

  // Column-major sparse form for CLP.
  std::vector<CoinBigIndex> starts{0};
  std::vector<int> indices;
  std::vector<double> values;
  for (int c = 0; c < cols; ++c) {
    for (int r = 0; r < rows; ++r) {
      if (a(r, c) != 0.0) {
        indices.push_back(r);
        values.push_back(a(r, c));
      }
    }
    starts.push_back(static_cast<CoinBigIndex>(indices.size()));
  }
  std::vector<double> col_lower(cols, -COIN_DBL_MAX), col_upper(cols, COIN_DBL_MAX);
  std::vector<double> objective(cols, 0.0);
  objective[d] = 1.0;
  col_upper[d] = 1.0;  // bounded even when every cone constraint is slack

  // As an oracle, CLP needs changes from its defaults. Its tolerances (1e-7) would let its
  // optimum be off by more than the 1e-9 it is held to. Its scaling ends some of these
  // programmes "optimal" with dual infeasibilities left in the unscaled problem (secondary
  // status 3), at margins far below the optimum (0.053 for 0.105 on one set of eight contacts).
  // And each of its two simplex methods alone stops short of the optimum on some degenerate
  // sets (the primal 0.317 for 0.365 on eight coplanar contacts, the dual 0 for 3.6e-8 with
  // mu = 1e-7). Both solve, and the better proven optimum at a feasible point is the answer:
  // the larger is never further from the optimum.
  auto solve = [&](bool dual, double& value) {
    ClpSimplex solver;
    solver.setLogLevel(0);
    if (oracle) {
      solver.setPrimalTolerance(1e-10);
      solver.setDualTolerance(1e-10);
      solver.scaling(0);
    }
    solver.loadProblem(cols, rows, starts.data(), indices.data(), values.data(), col_lower.data(),
                       col_upper.data(), objective.data(), lower.data(), upper.data());
    solver.setOptimizationDirection(-1.0);  // maximise
    if (dual) {
      solver.dual();
    } else {
      solver.primal();
    }
    if (solver.isProvenOptimal() && (!oracle || solver.secondaryStatus() == 0)) {
      // As the oracle, only a feasible point counts: CLP's dual simplex has claimed optima
      // whose point violates a row by 4e-6.
      const Eigen::Map<const Eigen::VectorXd> x(solver.getColSolution(), cols);
      const Eigen::VectorXd activity = a * x;
      if (oracle &&
          ((activity - lower).minCoeff() < -1e-9 || (activity - upper).maxCoeff() > 1e-9)) {
        return -1;
      }
      value = x(d);
      return 1;  // optimal
    }
    return solver.isProvenPrimalInfeasible() ? 0 : -1;  // infeasible, or nothing proven
  };
  double primal_value = -COIN_DBL_MAX, dual_value = -COIN_DBL_MAX;
  const int primal = solve(false, primal_value);
  const int dual = oracle ? solve(true, dual_value) : -1;
  if (primal < 0 && dual < 0) {
    result.solved = false;
    return result;
  }
  // Infeasible (sum f_z = n contradicts G f = 0): no internal force, margin 0.
  if (primal <= 0 && dual <= 0) return result;
  result.margin = std::max(0.0, std::max(primal_value, dual_value));
  result.force_closure = result.margin > 1e-9;
  return result;
}

}  // namespace tgc_test
