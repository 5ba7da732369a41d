#include "tactile_grasp_controller/core/max_min_program.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tactile_grasp_controller::core {
namespace {

// The data are O(1) (unit normals, friction coefficients, an orthonormal null-space basis).
constexpr double kDualTolerance = 1e-11;  // a multiplier this close to 0 proves nothing
// Relative to |s|_inf, smaller rates do not block: the first attempt's, and the careful
// second's, which takes no pivot that could make the basis ill-conditioned.
constexpr double kPivotTolerance = 1e-9;
constexpr double kCarefulPivotTolerance = 1e-7;
constexpr double kHarrisTolerance = 1e-12;      // slack a blocking row may be overstepped by
constexpr double kFeasibilityTolerance = 1e-9;  // what verified() lets pass
constexpr double kAcceptedViolation = 1e-8;     // the most an answer may be below the optimum
constexpr double kResidualTolerance = 1e-11;    // of the basis equations, on the updated inverse
constexpr double kMinReciprocalCondition = 1e-13;
constexpr int kRefactorPeriod = 40;  // pivots between fresh LU factorisations of the basis
constexpr int kCarefulRefactorPeriod = 4;

}  // namespace

MaxMinProgram::MaxMinProgram(int max_rows, int max_basis_rows)
    : max_rows_(std::max(max_rows, 1)),
      max_basis_rows_(std::max(max_basis_rows, 1)),
      p_(RowMajorMatrix::Zero(max_basis_rows_, kMaxVariables)),
      b_(Eigen::VectorXd::Zero(max_rows_)),
      term_row_(max_rows_),
      term_coefficient_(max_rows_),
      basis_values_(Eigen::VectorXd::Zero(max_basis_rows_ + 1)),
      slack_(Eigen::VectorXd::Zero(max_rows_)),
      rate_(Eigen::VectorXd::Zero(max_rows_)),
      in_basis_(max_rows_, 0),
      candidate_(max_rows_, 0),
      lu_(kMaxBasis) {}

bool MaxMinProgram::resize(int rows, int variables, int basis_rows) {
  if (rows < 1 || rows > max_rows_ || variables < 0 || variables > kMaxVariables ||
      basis_rows < 0 || basis_rows > max_basis_rows_) {
    return false;
  }
  rows_ = rows;
  variables_ = variables;
  basis_rows_ = basis_rows;
  invalid_row_ = false;
  for (int i = 0; i < rows_; ++i) {
    term_row_[i].fill(basis_rows_);
    term_coefficient_[i].fill(0.0);
  }
  b_.head(rows_).setZero();
  return true;
}

bool MaxMinProgram::setRow(int i, double offset, std::initializer_list<Term> terms) {
  if (i < 0 || i >= rows_) return false;
  term_row_[i].fill(basis_rows_);
  term_coefficient_[i].fill(0.0);
  bool valid = std::isfinite(offset) && terms.size() <= kMaxTerms;
  int count = 0;
  for (const Term& term : terms) {
    if (!valid) break;
    valid = term.basis_row >= 0 && term.basis_row < basis_rows_ && std::isfinite(term.coefficient);
    if (!valid) break;
    term_row_[i][count] = term.basis_row;
    term_coefficient_[i][count] = term.coefficient;
    ++count;
  }
  if (!valid) {
    invalid_row_ = true;
    term_row_[i].fill(basis_rows_);
    term_coefficient_[i].fill(0.0);
    b_(i) = -std::numeric_limits<double>::infinity();
    return false;
  }
  b_(i) = offset;
  return true;
}

template <typename Out>
void MaxMinProgram::rowCoefficients(int row, Out&& out) const {
  out.setZero();
  for (int k = 0; k < kMaxTerms; ++k) {
    if (term_coefficient_[row][k] == 0.0) continue;
    out += term_coefficient_[row][k] * p_.row(term_row_[row][k]).head(variables_).transpose();
  }
}

// v = P x for the first `variables_` entries of x, as dot products: for these sizes (tens of
// rows and columns) Eigen's general matrix-vector kernel costs more than the arithmetic.
template <typename Vector>
void MaxMinProgram::basisTimes(const Vector& x) {
  const auto head = x.head(variables_);
  for (int r = 0; r < basis_rows_; ++r) {
    basis_values_(r) = p_.row(r).head(variables_).dot(head.transpose());
  }
  basis_values_(basis_rows_) = 0.0;  // what unused terms point at
}

int MaxMinProgram::computeRatesAndBlock(bool bland) {
  // g_i = s_t - a_i^T s_z through v = P s_z, and with it the first pass of Harris' ratio test:
  // the largest step that oversteps no blocking row by more than the tolerance, kept as a
  // fraction (no division in the loop). Then, among the rows that block within it, the steepest
  // (a well-conditioned basis), or under Bland's rule the first.
  basisTimes(direction_);
  const double threshold = pivot_tolerance_ * std::max(1.0, direction_.cwiseAbs().maxCoeff());
  const double* slack = slack_.data();
  const std::uint8_t* in_basis = in_basis_.data();
  const double s_t = direction_(variables_);
  double bound_num = 1.0, bound_den = 0.0;  // +infinity
  int candidates = 0;
  for (int i = 0; i < rows_; ++i) {
    const double rate = s_t - rowTimesBasisValues(i);
    rate_(i) = rate;
    if (in_basis[i] || rate <= threshold) continue;
    candidate_[candidates++] = i;
    const double num = std::max(slack[i], 0.0) + kHarrisTolerance;
    if (bound_den == 0.0 || num * bound_den < bound_num * rate) {
      bound_num = num;
      bound_den = rate;
    }
  }
  int best = -1;
  for (int c = 0; c < candidates; ++c) {
    const int i = candidate_[c];
    if (std::max(slack[i], 0.0) * bound_den > bound_num * rate_(i)) continue;
    if (bland) return i;
    if (best < 0 || rate_(i) > rate_(best)) best = i;
  }
  return best;
}

void MaxMinProgram::computeSlacks() {
  basisTimes(y_);
  const double t = y_(variables_);
  for (int i = 0; i < rows_; ++i) slack_(i) = b_(i) - t + rowTimesBasisValues(i);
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
  rowCoefficients(first, inverse_.row(variables_).head(variables_).transpose());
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

void MaxMinProgram::pivot(int slot, int row, double step) {
  const int q = variables_ + 1;
  y_.head(q) += step * direction_.head(q);
  slack_.head(rows_) -= step * rate_.head(rows_);
  slack_(row) = 0.0;

  // w = (-a_row^T, 1) B^-1; the product form of the inverse with `row` in `slot`.
  // (Products are accumulated straight into their destinations: an expression around a
  // product would be evaluated into a heap temporary.)
  rowCoefficients(row, column_.head(variables_));
  for (int k = 0; k < q; ++k) {
    row_times_inverse_(k) =
        inverse_(variables_, k) - column_.head(variables_).dot(inverse_.col(k).head(variables_));
  }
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
      rowCoefficients(entry, basis_matrix_.row(k).head(variables_).transpose());
      basis_matrix_.row(k).head(variables_) *= -1.0;
      basis_matrix_(k, variables_) = 1.0;
      basis_rhs_(k) = b_(entry);
    }
  }
  lu_.compute(basis_matrix_);
  if (!(lu_.rcond() > kMinReciprocalCondition)) return false;
  inverse_ = lu_.inverse();
  y_ = lu_.solve(basis_rhs_);
  computeSlacks();
  for (int k = 0; k < q; ++k) {
    if (!artificial(basis_[k])) slack_(basis_[k]) = 0.0;
  }
  return true;
}

bool MaxMinProgram::verified() {
  const int q = variables_ + 1;
  computeSlacks();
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
      rowCoefficients(entry, column_.head(variables_));  // column_ is free here too
      direction_.head(variables_) -= lambda * column_.head(variables_);
      direction_(variables_) += lambda;
    }
  }
  direction_(variables_) -= 1.0;
  if (direction_.cwiseAbs().maxCoeff() > kResidualTolerance) return false;
  // And the point is feasible: rows too flat to block a step may have drifted.
  return slack_.head(rows_).minCoeff() >= -kFeasibilityTolerance;
}

MaxMinProgram::Solution MaxMinProgram::solve() {
  Solution solution;
  if (rows_ < 1) return solution;
  if (invalid_row_ || !p_.topLeftCorner(basis_rows_, variables_).allFinite()) return solution;
  const int q = variables_ + 1;
  // Within the compile-time capacity: no heap.
  y_.resize(q);
  direction_.resize(q);
  row_times_inverse_.resize(q);
  column_.resize(q);
  basis_rhs_.resize(q);
  // A breakdown (an ill-conditioned basis, a point that drifted out of the feasible set) is
  // retried once from the start, which is always feasible, with stricter pivots and frequent
  // refactorisations; both attempts share the iteration limit.
  solution = attempt(false, 0);
  if (solution.status == Status::kNumericalFailure) solution = attempt(true, solution.iterations);
  return solution;
}

MaxMinProgram::Solution MaxMinProgram::attempt(bool careful, int iterations) {
  Solution solution;
  solution.iterations = iterations;
  pivot_tolerance_ = careful ? kCarefulPivotTolerance : kPivotTolerance;
  const int refactor_period = careful ? kCarefulRefactorPeriod : kRefactorPeriod;
  const int q = variables_ + 1;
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
    const int row = computeRatesAndBlock(bland);
    if (row < 0) {
      solution.status = Status::kNumericalFailure;  // unbounded: no constant row
      return solution;
    }
    const double step = std::max(slack_(row), 0.0) / rate_(row);
    pivot(slot, row, step);
    ++solution.iterations;

    degenerate_run = step * rate_(row) <= kHarrisTolerance ? degenerate_run + 1 : 0;
    if (degenerate_run > 2 * q) bland = true;  // a possible cycle: Bland's rule from here on
    if (++since_refactor >= refactor_period) {
      if (!refactor()) {
        solution.status = Status::kNumericalFailure;
        return solution;
      }
      since_refactor = 0;
    }
  }

  // The answer is the value at the point itself, min_i (b_i + a_i^T z): always attained. The
  // multipliers prove that the optimum is at most t, so it lies within the point's largest
  // violation (rows too flat to block a step may drift) below t.
  const double violation = std::max(0.0, -slack_.head(rows_).minCoeff());
  if (violation > kAcceptedViolation) {
    solution.status = Status::kNumericalFailure;
    return solution;
  }
  solution.status = Status::kOptimal;
  solution.value = y_(variables_) - violation;
  return solution;
}

}  // namespace tactile_grasp_controller::core
