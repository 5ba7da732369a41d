// MaxMinProgram against known optima and against COIN-OR CLP on random and degenerate
// programmes: the same optimum within 1e-9.
#include <coin/ClpSimplex.hpp>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <limits>
#include <random>
#include <vector>

#include "tactile_grasp_controller/core/max_min_program.h"

using tactile_grasp_controller::core::MaxMinProgram;
using Status = MaxMinProgram::Status;

namespace {

// max t s.t. t - a_i^T z <= b_i, z and t free, by CLP. NaN when CLP proves nothing.
double clpMaxMin(const Eigen::MatrixXd& a, const Eigen::VectorXd& b) {
  const int rows = static_cast<int>(a.rows()), vars = static_cast<int>(a.cols());
  const int cols = vars + 1;
  std::vector<CoinBigIndex> starts{0};
  std::vector<int> indices;
  std::vector<double> values;
  for (int c = 0; c < cols; ++c) {
    for (int r = 0; r < rows; ++r) {
      const double v = c < vars ? -a(r, c) : 1.0;
      if (v != 0.0) {
        indices.push_back(r);
        values.push_back(v);
      }
    }
    starts.push_back(static_cast<CoinBigIndex>(indices.size()));
  }
  std::vector<double> col_lower(cols, -COIN_DBL_MAX), col_upper(cols, COIN_DBL_MAX);
  std::vector<double> objective(cols, 0.0), row_lower(rows, -COIN_DBL_MAX);
  objective[vars] = 1.0;
  ClpSimplex solver;
  solver.setLogLevel(0);
  // As an oracle, CLP needs three changes from its defaults. Its tolerances (1e-7) would let
  // its optimum be off by more than the 1e-9 it is held to. Its scaling ends some of these
  // programmes "optimal" with dual infeasibilities left in the unscaled problem (secondary
  // status 3), at margins far below the optimum (0.053 for 0.105 on one set of eight contacts).
  // And its primal simplex alone stops short on others.
  solver.setPrimalTolerance(1e-10);
  solver.setDualTolerance(1e-10);
  solver.scaling(0);
  solver.loadProblem(cols, rows, starts.data(), indices.data(), values.data(), col_lower.data(),
                     col_upper.data(), objective.data(), row_lower.data(), b.data());
  solver.setOptimizationDirection(-1.0);
  solver.dual();
  solver.primal();  // from the dual's basis: a check that it is optimal
  if (!solver.isProvenOptimal() || solver.secondaryStatus() != 0) return std::numeric_limits<double>::quiet_NaN();
  return solver.getColSolution()[vars];
}

MaxMinProgram::Solution solve(MaxMinProgram& program, const Eigen::MatrixXd& a,
                              const Eigen::VectorXd& b) {
  EXPECT_TRUE(program.resize(static_cast<int>(a.rows()), static_cast<int>(a.cols())));
  program.coefficients() = a;
  program.offsets() = b;
  return program.solve();
}

}  // namespace

TEST(MaxMinProgram, FindsTheLargestLowerBoundOfTwoLines) {
  // t <= z, t <= 2 - z, t <= 5: the lines cross at z = 1, t = 1.
  MaxMinProgram program(8);
  Eigen::MatrixXd a(3, 1);
  a << 1, -1, 0;
  Eigen::VectorXd b(3);
  b << 0, 2, 5;
  const auto solution = solve(program, a, b);
  ASSERT_EQ(solution.status, Status::kOptimal);
  EXPECT_NEAR(solution.value, 1.0, 1e-12);
  EXPECT_NEAR(program.argmax()(0), 1.0, 1e-12);
}

TEST(MaxMinProgram, WithoutVariablesTheAnswerIsTheSmallestOffset) {
  MaxMinProgram program(8);
  Eigen::MatrixXd a(3, 0);
  Eigen::VectorXd b(3);
  b << 3, -2, 7;
  const auto solution = solve(program, a, b);
  ASSERT_EQ(solution.status, Status::kOptimal);
  EXPECT_DOUBLE_EQ(solution.value, -2.0);
}

TEST(MaxMinProgram, UnboundedWithoutAConstantRowIsAFailureNotAnAnswer) {
  MaxMinProgram program(8);
  Eigen::MatrixXd a(2, 1);
  a << 1, 2;  // both rows grow with z
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2);
  EXPECT_EQ(solve(program, a, b).status, Status::kNumericalFailure);
}

TEST(MaxMinProgram, RejectsSizesBeyondItsCapacityAndNonFiniteData) {
  MaxMinProgram program(4);
  EXPECT_FALSE(program.resize(5, 2));
  EXPECT_FALSE(program.resize(0, 2));
  EXPECT_FALSE(program.resize(3, MaxMinProgram::kMaxVariables + 1));
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2, 1);
  Eigen::VectorXd b(2);
  b << 1.0, std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solve(program, a, b).status, Status::kInvalid);
  b(1) = 1.0;
  a(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(solve(program, a, b).status, Status::kInvalid);
}

TEST(MaxMinProgram, AgreesWithClpOnRandomAndDegenerateProgrammes) {
  std::mt19937 rng(20261214);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> variables_of(1, MaxMinProgram::kMaxVariables);
  MaxMinProgram program(200);
  int worst_iterations = 0;
  int degenerate = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int vars = variables_of(rng);
    const int rows = vars + 1 + std::uniform_int_distribution<int>(0, 150 - vars)(rng);
    Eigen::MatrixXd a(rows, vars);
    Eigen::VectorXd b(rows);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < vars; ++j) a(i, j) = normal(rng);
      b(i) = normal(rng);
    }
    switch (trial % 4) {
      case 1:  // every row through one point: all tight at the start (maximal degeneracy)
        b.setConstant(0.3);
        ++degenerate;
        break;
      case 2:  // duplicated rows and a few sparse ones
        for (int i = 1; i < rows; i += 3) {
          a.row(i) = a.row(i - 1);
          b(i) = b(i - 1);
        }
        for (int i = 2; i < rows; i += 5) {
          a.row(i).setZero();
          a(i, i % vars) = 1.0;
        }
        break;
      case 3:  // integer data: many exact ties in the ratio test
        a = a.array().round();
        b = b.array().round();
        break;
      default:
        break;
    }
    a.row(rows - 1).setZero();  // the constant row bounds t
    b(rows - 1) = 2.0;
    const auto solution = solve(program, a, b);
    const double reference = clpMaxMin(a, b);
    ASSERT_EQ(solution.status, Status::kOptimal) << "trial " << trial;
    ASSERT_FALSE(std::isnan(reference)) << "trial " << trial;
    ASSERT_NEAR(solution.value, reference, 1e-9) << "trial " << trial;
    // The maximiser is feasible and attains the value.
    const Eigen::VectorXd slack =
        (b + a * program.argmax()).array() - solution.value;
    ASSERT_GE(slack.minCoeff(), -1e-9) << "trial " << trial;
    worst_iterations = std::max(worst_iterations, solution.iterations);
  }
  EXPECT_GT(degenerate, 0);
  EXPECT_LT(worst_iterations, MaxMinProgram::kMaxIterations);
  std::printf("worst case: %d pivots\n", worst_iterations);
}
