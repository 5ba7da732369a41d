#include "tactile_grasp_controller/core/force_closure.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactile_grasp_controller::core {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRankThreshold = 1e-9;  // relative to the largest singular value of G
constexpr double kClosureThreshold = 1e-9;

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

Eigen::Vector3d centroidOf(const Contact* contacts, std::size_t count) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < count; ++i) centroid += contacts[i].position;
  return count == 0 ? centroid : Eigen::Vector3d(centroid / static_cast<double>(count));
}

double graspSize(const Contact* contacts, std::size_t count, const Eigen::Vector3d& centroid) {
  double size = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    size = std::max(size, (contacts[i].position - centroid).norm());
  }
  return size > 1e-9 ? size : 1.0;
}

int wrenchesPerContact(ContactModel model) { return model == ContactModel::kSoftFinger ? 4 : 3; }

// G^T into the first six columns of `out` (k n rows), without allocating.
template <typename Out>
void fillTransposedGraspMatrix(const Contact* contacts, std::size_t count, ContactModel model,
                               Out& out) {
  const int k = wrenchesPerContact(model);
  const Eigen::Vector3d centroid = centroidOf(contacts, count);
  const double size = graspSize(contacts, count, centroid);
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Matrix3d r = contactRotation(contacts[i].normal);
    const Eigen::Vector3d p = (contacts[i].position - centroid) / size;
    // Ad^T_{T_oc}^{-1} B: forces rotate into O, torques gain p x f, torsion acts about n.
    auto rows = out.block(k * static_cast<int>(i), 0, k, 6);
    rows.setZero();
    rows.template topLeftCorner<3, 3>() = r.transpose();
    rows.template topRightCorner<3, 3>() = (hat(p) * r).transpose();
    // The torsion variable is f_tau / size, so its column is the bare normal.
    if (k == 4) rows.template bottomRightCorner<1, 3>() = r.col(2).transpose();
  }
}

}  // namespace

Eigen::MatrixXd graspMatrix(const std::vector<Contact>& contacts, ContactModel model) {
  const int k = wrenchesPerContact(model);
  Eigen::MatrixXd g_t(k * static_cast<int>(contacts.size()), 6);
  fillTransposedGraspMatrix(contacts.data(), contacts.size(), model, g_t);
  return g_t.transpose();
}

double graspSize(const std::vector<Contact>& contacts) {
  return graspSize(contacts.data(), contacts.size(), centroidOf(contacts.data(), contacts.size()));
}

ForceClosureSolver::ForceClosureSolver(const FrictionModel& friction)
    : friction_(friction),
      qr_(kMaxForces, 7),
      program_(static_cast<int>(kMaxContacts) * (std::max(friction.cone_edges, 0) + 3) + 1,
               kMaxForces) {
  if (friction.cone_edges < 3) {
    throw std::invalid_argument("force closure needs at least 3 friction cone edges");
  }
  for (int j = 0; j < friction.cone_edges; ++j) {
    const double t = 2.0 * kPi * j / friction.cone_edges;
    edge_cos_.push_back(std::cos(t));
    edge_sin_.push_back(std::sin(t));
  }
}

const ForceClosureResult& ForceClosureSolver::evaluate(const Contact* contacts, std::size_t count) {
  result_ = ForceClosureResult{};
  force_size_ = 0;
  if (count == 0) return result_;
  if (count > kMaxContacts) {
    result_.solved = false;
    return result_;
  }
  const int k = wrenchesPerContact(friction_.contact_model);
  const int n = static_cast<int>(count);
  const int forces = k * n;

  // E^T = [G^T 1_z]: the internal forces (G f = 0) with sum f_z = n.
  constraints_t_.resize(forces, 7);
  fillTransposedGraspMatrix(contacts, count, friction_.contact_model, constraints_t_);
  constraints_t_.col(6).setZero();
  for (int i = 0; i < n; ++i) constraints_t_(k * i + 2, 6) = 1.0;
  if (!constraints_t_.allFinite()) {
    result_.solved = false;
    return result_;
  }
  // rank(G) from the singular values of G^T, or of its R when G^T is taller than 6 (Householder
  // QR is column by column, so G^T's R is the top-left block of E^T's). Below 7 forces G cannot
  // have a null space with sum f_z = n, and Eigen's QR of a wide matrix would allocate.
  auto rank = [](const auto& sigma) {
    const double cutoff = std::max(sigma.size() > 0 ? sigma(0) * kRankThreshold : 0.0,
                                   std::numeric_limits<double>::min());
    int r = 0;
    for (Eigen::Index i = 0; i < sigma.size(); ++i) r += sigma(i) > cutoff ? 1 : 0;
    return r;
  };
  if (forces < 7) {
    r_small_ = constraints_t_.topLeftCorner(forces, 6);
    svd_small_.compute(r_small_);
    result_.rank = rank(svd_small_.singularValues());
    return result_;  // at most rank 6 with no internal force at all
  }
  qr_.compute(constraints_t_);
  r_ = qr_.matrixQR().topLeftCorner<6, 6>().triangularView<Eigen::Upper>();
  svd_.compute(r_);
  result_.rank = rank(svd_.singularValues());
  result_.surjective = result_.rank == 6;
  if (!result_.surjective || forces <= 7) return result_;

  // sum f_z = n contradicts G f = 0 when 1_z lies in G's row space (every contact separates
  // under one motion): no internal force at all.
  const double r66 = qr_.matrixQR()(6, 6);
  if (std::abs(r66) <= kRankThreshold * std::sqrt(static_cast<double>(n))) return result_;

  // f = f0 + N z: N is Q's columns 7 onwards (an orthonormal basis of the null space), and f0
  // the minimum-norm solution Q R^-T e, e = (0, ..., 0, n), which is n / R66 times Q's column
  // 6. (1_z is a column of E^T, so f0 is also the internal force nearest to a unit normal
  // force at every contact: the start z = 0 is that force.)
  q_.resize(forces, forces);
  q_ = qr_.householderQ();
  const int variables = forces - 7;
  particular_ = q_.col(6) * (n / r66);
  const int m = friction_.cone_edges;
  const int rows = n * (m + 1 + (k == 4 ? 2 : 0)) + 1;
  if (!program_.resize(rows, variables, forces)) {
    result_.solved = false;
    return result_;
  }
  // The programme's basis rows are N's rows, one per force component; each row of the
  // programme is the slack of one cone face, torsion bound or normal force, b_i + a_i^T z, with
  // a_i a combination of at most three of them.
  program_.basis() = q_.middleCols(7, variables);
  const double size = graspSize(contacts, count, centroidOf(contacts, count));
  const double mu_inscribed = friction_.mu * std::cos(kPi / m);
  const double mu_torsion = friction_.mu_torsion / size;  // f_tau is scaled by the size in G
  const auto& f0 = particular_;
  int row = 0;
  for (int i = 0; i < n; ++i) {
    const int fx = k * i, fy = fx + 1, fz = fx + 2, ftau = fx + 3;
    for (int j = 0; j < m; ++j) {
      const double c = edge_cos_[j], s = edge_sin_[j];
      program_.setRow(row++, mu_inscribed * f0(fz) - c * f0(fx) - s * f0(fy),
                      {{fz, mu_inscribed}, {fx, -c}, {fy, -s}});
    }
    if (k == 4) {
      for (const double sign : {1.0, -1.0}) {
        program_.setRow(row++, mu_torsion * f0(fz) - sign * f0(ftau),
                        {{fz, mu_torsion}, {ftau, -sign}});
      }
    }
    program_.setRow(row++, f0(fz), {{fz, 1.0}});
  }
  program_.setRow(row, 1.0, {});  // d <= 1: bounded even when every cone constraint is slack

  const MaxMinProgram::Solution solution = program_.solve();
  result_.iterations = solution.iterations;
  if (solution.status != MaxMinProgram::Status::kOptimal) {
    result_.solved = false;
    return result_;
  }
  force_.resize(forces);
  force_.noalias() = q_.middleCols(7, variables) * program_.argmax();
  force_ += particular_;
  force_size_ = forces;
  result_.margin = std::max(0.0, solution.value);
  result_.force_closure = result_.margin > kClosureThreshold;
  return result_;
}

ForceClosureResult evaluateForceClosure(const std::vector<Contact>& contacts,
                                        const FrictionModel& friction) {
  ForceClosureSolver solver(friction);
  return solver.evaluate(contacts.data(), contacts.size());
}

}  // namespace tactile_grasp_controller::core
