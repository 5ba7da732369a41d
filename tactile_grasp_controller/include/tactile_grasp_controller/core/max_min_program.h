// The largest lower bound of a set of affine functions: maximise t over (z, t) subject to
//   t <= b_i + a_i^T z   for every row i,   z free.
// This is the linear programme behind force closure (t is the margin, the rows are the friction
// cones' faces in the null space of the grasp matrix). It always has the feasible start z = 0,
// t = min b_i, so no phase I is needed; it is bounded when one row is constant (a_i = 0).
//
// The rows are given factored, a_i^T = sum_k c_ik p_(j_ik)^T: a few (at most kMaxTerms) rows of
// a dense basis P. Force closure has many rows (cone faces) over few basis rows (force
// components), so a step's rates cost one product with P instead of one with every row; a
// dense A is the case P = A, a_i = 1 * p_i.
//
// Solved by the primal simplex in inequality form (the active-set view: a basis is a set of
// dim(z) + 1 rows held as equalities) on storage sized once by the constructor: solve()
// allocates nothing, locks nothing and runs at most kMaxIterations pivots, so it may run in
// the control cycle. Pricing is Dantzig's rule with Harris' ratio test; after a run of
// degenerate pivots it switches to Bland's rule against cycling (with the tolerances, Bland's
// proof does not strictly hold: the iteration limit is the guarantee). A numerical breakdown is
// retried once from the start, carefully.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cstdint>
#include <initializer_list>
#include <vector>

namespace tactile_grasp_controller::core {

class MaxMinProgram {
 public:
  enum class Status : std::uint8_t {
    kOptimal,
    kIterationLimit,    // kMaxIterations pivots without proof of optimality
    kNumericalFailure,  // a vanishing pivot or an unbounded direction (no constant row)
    kInvalid,           // sizes beyond the capacity, or non-finite data
  };
  struct Solution {
    Status status = Status::kInvalid;
    double value = 0.0;  // t at the optimum (meaningful only for kOptimal)
    int iterations = 0;  // pivots
  };

  // For both attempts together: about twice the most that force closure of up to 8 contacts
  // with up to 16 cone edges took on the tests' random and degenerate sets (140); with about
  // 1.8 us per pivot for 8 soft contacts and 16 edges, a solve ends within about 0.55 ms.
  static constexpr int kMaxIterations = 300;
  // z's dimension is bounded at compile time so that the basis (q x q, q = variables + 1)
  // lives inside the object: Eigen resizes such matrices without touching the heap.
  static constexpr int kMaxVariables = 31;

  static constexpr int kMaxTerms = 3;
  struct Term {
    int basis_row;
    double coefficient;
  };

  // Non-real-time: reserves the storage for up to `max_rows` rows over up to `max_basis_rows`
  // basis rows.
  MaxMinProgram(int max_rows, int max_basis_rows);

  // Real-time from here on. Sets the size of the next problem. False (and nothing changed)
  // when the sizes exceed the capacity.
  bool resize(int rows, int variables, int basis_rows);
  // P, basis_rows x variables (row-major: rows are written and read one by one).
  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::Block<RowMajorMatrix> basis() { return p_.topLeftCorner(basis_rows_, variables_); }
  // Row i: t <= offset + sum of the terms' coefficient * p_(basis_row)^T z. False for more
  // than kMaxTerms terms, a basis row out of range or a non-finite number (the row is then
  // left constant at -infinity, so that solve() reports kInvalid).
  bool setRow(int i, double offset, std::initializer_list<Term> terms);
  int rows() const { return rows_; }
  int variables() const { return variables_; }

  Solution solve();
  // The maximiser z of the last kOptimal solve.
  auto argmax() const { return y_.head(variables_); }

 private:
  // A basis slot holds a row index (>= 0), or ~j for the artificial bound "z_j = 0" of the
  // start, which may leave in either direction and never comes back.
  static bool artificial(int slot_entry) { return slot_entry < 0; }

  void start();
  // One run of the simplex from the start; `careful`: stricter pivots, frequent refactoring.
  Solution attempt(bool careful, int iterations);
  // The slot to leave the basis, or -1 when the multipliers prove optimality.
  int chooseLeaving(bool bland) const;
  // The rates of every row's slack along direction_ (into rate_), and the row to enter along
  // it, or -1 if none blocks.
  int computeRatesAndBlock(bool bland);
  void pivot(int slot, int row, double step);
  // a_row^T into `out` (variables long).
  template <typename Out>
  void rowCoefficients(int row, Out&& out) const;
  // sum_k c_ik v_(j_ik) over row i's terms, with v = basis_values_ (P times some vector).
  double rowTimesBasisValues(int row) const {
    const int* index = term_row_[row].data();
    const double* c = term_coefficient_[row].data();
    const double* v = basis_values_.data();
    return c[0] * v[index[0]] + c[1] * v[index[1]] + c[2] * v[index[2]];
  }
  // The slacks at y_, from the data (into slack_).
  void computeSlacks();
  template <typename Vector>
  void basisTimes(const Vector& x);
  // Recomputes the inverse of the basis, the point and the slacks from scratch (LU).
  bool refactor();
  // At a candidate optimum: the slacks recomputed from the data, and the basis equations and
  // multipliers checked against them, without refactoring.
  bool verified();

  static constexpr int kMaxBasis = kMaxVariables + 1;
  using BasisMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxBasis, kMaxBasis>;
  using BasisVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxBasis, 1>;

  int max_rows_, max_basis_rows_;
  double pivot_tolerance_ = 0.0;
  int rows_ = 0, variables_ = 0, basis_rows_ = 0;
  RowMajorMatrix p_;   // max_basis_rows x kMaxVariables, used through its top-left block
  Eigen::VectorXd b_;  // max_rows
  // Every row has exactly kMaxTerms terms (unused ones point at the zero entry
  // basis_values_(basis_rows_) with coefficient 0): a branch-free inner loop.
  std::vector<std::array<int, kMaxTerms>> term_row_;             // max_rows
  std::vector<std::array<double, kMaxTerms>> term_coefficient_;  // max_rows
  bool invalid_row_ = false;
  Eigen::VectorXd basis_values_;  // max_basis_rows + 1: P z or P s, then a 0

  // Per row, max_rows long, used through their heads.
  Eigen::VectorXd slack_;  // b_i + a_i^T z - t >= 0 at the current vertex
  Eigen::VectorXd rate_;   // the slack's rate of decrease along the direction
  std::vector<std::uint8_t> in_basis_;
  std::vector<int> candidate_;  // rows that may block the current step

  // The basis, q = variables + 1 (the last coordinate is t).
  BasisVector y_;                  // the current vertex (z, t)
  BasisVector direction_;          // s
  BasisVector row_times_inverse_;  // w = (row entering)^T B^-1
  BasisVector column_;             // u = B^-1 e_slot
  BasisVector basis_rhs_;
  BasisMatrix inverse_;  // B^-1
  BasisMatrix basis_matrix_;
  Eigen::PartialPivLU<BasisMatrix> lu_;
  std::array<int, kMaxBasis> basis_{};
};

}  // namespace tactile_grasp_controller::core
