#include "tactile_grasp_controller/core/max_min_program.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tactile_grasp_controller::core {
namespace {

// The data are O(1) (unit normals, friction coefficients, an orthonormal null-space basis).
constexpr double kDualTolerance = 1e-11;    // a multiplier this close to 0 proves nothing
constexpr double kPivotTolerance = 1e-9;    // relative to |s|_inf: smaller rates do not block
constexpr double kHarrisTolerance = 1e-12;  // slack a blocking row may be overstepped by
constexpr double kFeasibilityTolerance = 1e-9;
constexpr double kResidualTolerance = 1e-11;  // of the basis equations, on the updated inverse
constexpr double kMinReciprocalCondition = 1e-13;
constexpr int kRefactorPeriod = 40;  // pivots between fresh LU factorisations of the basis

}  // namespace

MaxMinProgram::MaxMinProgram(int max_rows)
    : max_rows_(std::max(max_rows, 1)),
      a_(RowMajorMatrix::Zero(max_rows_, kMaxVariables)),
      b_(Eigen::VectorXd::Zero(max_rows_)),
      slack_(Eigen::VectorXd::Zero(max_rows_)),
      rate_(Eigen::VectorXd::Zero(max_rows_)),
      in_basis_(max_rows_, 0),
      lu_(kMaxBasis) {}

bool MaxMinProgram::resize(int rows, int variables) {
  if (rows < 1 || rows > max_rows_ || variables < 0 || variables > kMaxVariables) return false;
  rows_ = rows;
  variables_ = variables;
  return true;
}

void MaxMinProgram::start() {
  const int q = variables_ + 1;
  int first = 0;
  for (int i = 1; i < rows_; ++i) {
    if (b_(i) < b_(first)) first = i;
  }
  y_.setZero(q);
  y_(variables_) = b_(first);
  slack_.head(rows_) = b_.head(rows_).array() - b_(first);
  std::fill(in_basis_.begin(), in_basis_.begin() + rows_, 0);
  for (int j = 0; j < variables_; ++j) basis_[j] = ~j;
  basis_[variables_] = first;
  in_basis_[first] = 1;
  // B = [I 0; -a_first^T 1], so B^-1 = [I 0; a_first^T 1].
  inverse_.setIdentity(q, q);
  inverse_.row(variables_).head(variables_) = a_.row(first).head(variables_);
}

int MaxMinProgram::chooseLeaving(bool bland) const {
  // The multipliers of the basis rows: lambda = B^-T e_t, the last row of B^-1.
  int best = -1;
  double best_score = 0.0;
  int best_order = 0;
  for (int k = 0; k <= variables_; ++k) {
    const double lambda = inverse_(variables_, k);
    const bool free_bound = artificial(basis_[k]);
    const double score = free_bound ? std::abs(lambda) : -lambda;
    if (score <= kDualTolerance) continue;
    // Bland's order: the artificial bounds first, then the rows by index.
    const int order = free_bound ? ~basis_[k] : variables_ + basis_[k];
    if (best < 0 || (bland ? order < best_order : score > best_score)) {
      best = k;
      best_score = score;
      best_order = order;
    }
  }
  return best;
}

int MaxMinProgram::chooseEntering(bool bland) const {
  const double threshold =
      kPivotTolerance * std::max(1.0, direction_.cwiseAbs().maxCoeff());
  const double* slack = slack_.data();
  const double* rate = rate_.data();
  const std::uint8_t* in_basis = in_basis_.data();
  // Harris: the largest step that oversteps no blocking row by more than the tolerance, kept
  // as a fraction (no division in the loop)...
  double bound_num = 1.0, bound_den = 0.0;  // +infinity
  for (int i = 0; i < rows_; ++i) {
    if (in_basis[i] || rate[i] <= threshold) continue;
    const double num = std::max(slack[i], 0.0) + kHarrisTolerance;
    if (num * bound_den < bound_num * rate[i] || bound_den == 0.0) {
      bound_num = num;
      bound_den = rate[i];
    }
  }
  if (bound_den == 0.0) return -1;
  // ...then, among the rows that block within it, the steepest (a well-conditioned basis), or
  // under Bland's rule the first.
  int best = -1;
  for (int i = 0; i < rows_; ++i) {
    if (in_basis[i] || rate[i] <= threshold) continue;
    if (std::max(slack[i], 0.0) * bound_den > bound_num * rate[i]) continue;
    if (bland) return i;
    if (best < 0 || rate[i] > rate[best]) best = i;
  }
  return best;
}

void MaxMinProgram::pivot(int slot, int row, double step) {
  const int q = variables_ + 1;
  y_.head(q) += step * direction_.head(q);
  slack_.head(rows_) -= step * rate_.head(rows_);
  slack_(row) = 0.0;

  // w = (-a_row^T, 1) B^-1; the product form of the inverse with `row` in `slot`.
  // (Products are accumulated straight into their destinations: an expression around a
  // product would be evaluated into a heap temporary.)
  row_times_inverse_ = inverse_.row(variables_).transpose();
  row_times_inverse_.transpose().noalias() -=
      a_.row(row).head(variables_) * inverse_.topRows(variables_);
  const double p = row_times_inverse_(slot);
  column_ = inverse_.col(slot);
  row_times_inverse_ /= p;
  inverse_.noalias() -= column_ * row_times_inverse_.transpose();
  inverse_.col(slot) = column_ / p;

  if (!artificial(basis_[slot])) in_basis_[basis_[slot]] = 0;
  basis_[slot] = row;
  in_basis_[row] = 1;
}

bool MaxMinProgram::refactor() {
  const int q = variables_ + 1;
  basis_matrix_.setZero(q, q);
  for (int k = 0; k < q; ++k) {
    const int entry = basis_[k];
    if (artificial(entry)) {
      basis_matrix_(k, ~entry) = 1.0;
      basis_rhs_(k) = 0.0;
    } else {
      basis_matrix_.row(k).head(variables_) = -a_.row(entry).head(variables_);
      basis_matrix_(k, variables_) = 1.0;
      basis_rhs_(k) = b_(entry);
    }
  }
  lu_.compute(basis_matrix_);
  if (!(lu_.rcond() > kMinReciprocalCondition)) return false;
  inverse_ = lu_.inverse();
  y_ = lu_.solve(basis_rhs_);
  const auto z = y_.head(variables_);
  slack_.head(rows_).noalias() = a_.topLeftCorner(rows_, variables_) * z;
  slack_.head(rows_) += b_.head(rows_);
  slack_.head(rows_).array() -= y_(variables_);
  for (int k = 0; k < q; ++k) {
    if (!artificial(basis_[k])) slack_(basis_[k]) = 0.0;
  }
  return true;
}

bool MaxMinProgram::verified() {
  const int q = variables_ + 1;
  const auto z = y_.head(variables_);
  slack_.head(rows_).noalias() = a_.topLeftCorner(rows_, variables_) * z;
  slack_.head(rows_) += b_.head(rows_);
  slack_.head(rows_).array() -= y_(variables_);
  // B^T lambda = e_t, accumulated row by row of B into direction_ (free at this point).
  direction_.setZero();
  for (int k = 0; k < q; ++k) {
    const int entry = basis_[k];
    const double lambda = inverse_(variables_, k);
    if (artificial(entry)) {
      if (std::abs(y_(~entry)) > kResidualTolerance) return false;
      direction_(~entry) += lambda;
    } else {
      if (std::abs(slack_(entry)) > kResidualTolerance) return false;
      direction_.head(variables_) -= lambda * a_.row(entry).head(variables_).transpose();
      direction_(variables_) += lambda;
    }
  }
  direction_(variables_) -= 1.0;
  return direction_.cwiseAbs().maxCoeff() <= kResidualTolerance;
}

MaxMinProgram::Solution MaxMinProgram::solve() {
  Solution solution;
  if (rows_ < 1) return solution;
  if (!a_.topLeftCorner(rows_, variables_).allFinite() || !b_.head(rows_).allFinite()) {
    return solution;
  }
  const int q = variables_ + 1;
  // Within the compile-time capacity: no heap.
  y_.resize(q);
  direction_.resize(q);
  row_times_inverse_.resize(q);
  column_.resize(q);
  basis_rhs_.resize(q);
  start();

  bool bland = false;
  int degenerate_run = 0;
  int since_refactor = 0;
  while (true) {
    int slot = chooseLeaving(bland);
    if (slot < 0) {
      // Optimal on the updated inverse: confirmed by the residuals, or else on a fresh
      // factorisation.
      if (verified()) break;
      if (!refactor()) {
        solution.status = Status::kNumericalFailure;
        return solution;
      }
      since_refactor = 0;
      slot = chooseLeaving(bland);
      if (slot < 0) break;
    }
    if (solution.iterations >= kMaxIterations) {
      solution.status = Status::kIterationLimit;
      return solution;
    }

    // Leave the slot's row (into its interior) or release the artificial bound towards a
    // larger t: s = -sigma B^-1 e_slot, so that the slot's row moves by -sigma and t by
    // -sigma lambda > 0.
    const double lambda = inverse_(variables_, slot);
    const double sigma = artificial(basis_[slot]) && lambda > 0.0 ? -1.0 : 1.0;
    direction_.head(q) = -sigma * inverse_.col(slot);
    rate_.head(rows_).setConstant(direction_(variables_));
    rate_.head(rows_).noalias() -= a_.topLeftCorner(rows_, variables_) * direction_.head(variables_);

    const int row = chooseEntering(bland);
    if (row < 0) {
      solution.status = Status::kNumericalFailure;  // unbounded: no constant row
      return solution;
    }
    const double step = std::max(slack_(row), 0.0) / rate_(row);
    pivot(slot, row, step);
    ++solution.iterations;

    degenerate_run = step * rate_(row) <= kHarrisTolerance ? degenerate_run + 1 : 0;
    if (degenerate_run > 2 * q) bland = true;  // a possible cycle: Bland's rule from here on
    if (++since_refactor >= kRefactorPeriod) {
      if (!refactor()) {
        solution.status = Status::kNumericalFailure;
        return solution;
      }
      since_refactor = 0;
    }
  }

  for (int i = 0; i < rows_; ++i) {
    if (slack_(i) < -kFeasibilityTolerance) {
      solution.status = Status::kNumericalFailure;
      return solution;
    }
  }
  solution.status = Status::kOptimal;
  solution.value = y_(variables_);
  return solution;
}

}  // namespace tactile_grasp_controller::core
