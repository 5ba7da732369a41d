#include "tactile_grasp_controller/core/force_closure.h"

#include <coin/ClpSimplex.hpp>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

namespace tactile_grasp_controller::core {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Contact frame axes: z along the normal, x and y any orthonormal completion.
Eigen::Matrix3d contactRotation(const Eigen::Vector3d& normal) {
  const Eigen::Vector3d z = normal.normalized();
  const Eigen::Vector3d helper =
      std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = helper.cross(z).normalized();
  Eigen::Matrix3d rotation;
  rotation.col(0) = x;
  rotation.col(1) = z.cross(x);
  rotation.col(2) = z;
  return rotation;
}

Eigen::Matrix3d hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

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

Eigen::MatrixXd graspMatrix(const std::vector<Contact>& contacts, ContactModel model) {
  const int k = wrenchesPerContact(model);
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(6, k * static_cast<int>(contacts.size()));
  const Eigen::Vector3d centroid = centroidOf(contacts);
  const double size = graspSize(contacts, centroid);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Eigen::Matrix3d r = contactRotation(contacts[i].normal);
    const Eigen::Vector3d p = (contacts[i].position - centroid) / size;
    // Ad^T_{T_oc}^{-1} B: forces rotate into O, torques gain p x f, torsion acts about n.
    auto block = g.middleCols(k * static_cast<int>(i), k);
    block.topLeftCorner<3, 3>() = r;
    block.bottomLeftCorner<3, 3>() = hat(p) * r;
    // The torsion variable is f_tau / size, so its column is the bare normal.
    if (k == 4) block.bottomRightCorner<3, 1>() = r.col(2);
  }
  return g;
}

ForceClosureResult evaluateForceClosure(const std::vector<Contact>& contacts,
                                        const FrictionModel& friction) {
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

  ClpSimplex solver;
  solver.setLogLevel(0);
  solver.loadProblem(cols, rows, starts.data(), indices.data(), values.data(), col_lower.data(),
                     col_upper.data(), objective.data(), lower.data(), upper.data());
  solver.setOptimizationDirection(-1.0);  // maximise
  solver.primal();
  if (!solver.isProvenOptimal()) return result;
  result.margin = std::max(0.0, solver.getColSolution()[d]);
  result.force_closure = result.margin > 1e-9;
  return result;
}

}  // namespace tactile_grasp_controller::core
