// The test oracle of ForceClosureSolver: the same linear programme, built row by row as the
// paper states it (no elimination of the equalities), solved by COIN-OR CLP.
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

int wrenchesPerContact(ContactModel model) { return model == ContactModel::kSoftFinger ? 4 : 3; }

std::vector<double> forClp(const Eigen::VectorXd& v) {
  std::vector<double> out(v.data(), v.data() + v.size());
  for (double& x : out) x = std::max(-COIN_DBL_MAX, std::min(COIN_DBL_MAX, x));
  return out;
}

}  // namespace

ClpAnswer clpMaximise(const ClpProgramme& p, ClpSettings settings) {
  const bool oracle = settings == ClpSettings::kOracle;
  const int rows = static_cast<int>(p.a.rows()), cols = static_cast<int>(p.a.cols());
  // Column-major sparse form for CLP.
  std::vector<CoinBigIndex> starts{0};
  std::vector<int> indices;
  std::vector<double> values;
  for (int c = 0; c < cols; ++c) {
    for (int r = 0; r < rows; ++r) {
      if (p.a(r, c) != 0.0) {
        indices.push_back(r);
        values.push_back(p.a(r, c));
      }
    }
    starts.push_back(static_cast<CoinBigIndex>(indices.size()));
  }
  const auto row_lower = forClp(p.row_lower), row_upper = forClp(p.row_upper);
  const auto col_lower = forClp(p.col_lower), col_upper = forClp(p.col_upper);
  const auto objective = forClp(p.objective);

  // As an oracle, CLP needs changes from its defaults. Its tolerances (1e-7) would let its
  // optimum be off by more than the 1e-9 it is held to. Its scaling ends some of these
  // programmes "optimal" with dual infeasibilities left in the unscaled problem (secondary
  // status 3), at margins far below the optimum (0.053 for 0.105 on one set of eight contacts).
  // And each of its two simplex methods alone stops short of the optimum on some degenerate
  // sets (the primal 0.317 for 0.365 on eight coplanar contacts, the dual 0 for 3.6e-8 with
  // mu = 1e-7). Both solve, and the better proven optimum at a feasible point is the answer:
  // the larger is never further from the optimum.
  ClpAnswer best;
  bool infeasible = false;
  for (const bool dual : {false, true}) {
    if (dual && !oracle) break;
    ClpSimplex solver;
    solver.setLogLevel(0);
    if (oracle) {
      solver.setPrimalTolerance(1e-10);
      solver.setDualTolerance(1e-10);
      solver.scaling(0);
    }
    solver.loadProblem(cols, rows, starts.data(), indices.data(), values.data(), col_lower.data(),
                       col_upper.data(), objective.data(), row_lower.data(), row_upper.data());
    solver.setOptimizationDirection(-1.0);  // maximise
    if (dual) {
      solver.dual();
    } else {
      solver.primal();
    }
    if (solver.isProvenOptimal() && (!oracle || solver.secondaryStatus() == 0)) {
      const Eigen::Map<const Eigen::VectorXd> x(solver.getColSolution(), cols);
      // As the oracle, only a feasible point counts: CLP's dual simplex has claimed optima
      // whose point violates a row by 4e-6.
      const Eigen::VectorXd activity = p.a * x;
      if (oracle && ((activity - p.row_lower).minCoeff() < -1e-9 ||
                     (activity - p.row_upper).maxCoeff() > 1e-9)) {
        continue;
      }
      if (best.kind != ClpAnswer::Kind::kOptimal || p.objective.dot(x) > p.objective.dot(best.x)) {
        best.kind = ClpAnswer::Kind::kOptimal;
        best.x = x;
      }
    } else if (solver.isProvenPrimalInfeasible()) {
      infeasible = true;
    }
  }
  if (best.kind != ClpAnswer::Kind::kOptimal && infeasible)
    best.kind = ClpAnswer::Kind::kInfeasible;
  return best;
}

ForceClosureResult clpForceClosure(const std::vector<Contact>& contacts,
                                   const FrictionModel& friction, ClpSettings settings) {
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
  const double size = tactile_grasp_controller::core::graspSize(contacts);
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

  Eigen::VectorXd col_lower = Eigen::VectorXd::Constant(cols, -COIN_DBL_MAX);
  Eigen::VectorXd col_upper = Eigen::VectorXd::Constant(cols, COIN_DBL_MAX);
  Eigen::VectorXd objective = Eigen::VectorXd::Zero(cols);
  objective(d) = 1.0;
  col_upper(d) = 1.0;  // bounded even when every cone constraint is slack
  const ClpAnswer answer =
      clpMaximise({a, lower, upper, col_lower, col_upper, objective}, settings);
  if (answer.kind == ClpAnswer::Kind::kNothingProven) {
    result.solved = false;
    return result;
  }
  // Infeasible (sum f_z = n contradicts G f = 0): no internal force, margin 0.
  if (answer.kind == ClpAnswer::Kind::kInfeasible) return result;
  result.margin = std::max(0.0, answer.x(d));
  result.force_closure = result.margin > 1e-9;
  return result;
}

}  // namespace tgc_test
