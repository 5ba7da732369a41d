// The force-closure linear programme solved by COIN-OR CLP: the oracle of the real-time
// ForceClosureSolver in the tests and the "before" figure of the benchmark. It allocates.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "tactile_grasp_controller/core/force_closure.h"

namespace tgc_test {

using tactile_grasp_controller::core::Contact;
using tactile_grasp_controller::core::FrictionModel;

// A linear programme as CLP takes it: maximise objective^T x subject to
// row_lower <= a x <= row_upper and col_lower <= x <= col_upper (infinities allowed).
struct ClpProgramme {
  Eigen::MatrixXd a;
  Eigen::VectorXd row_lower, row_upper, col_lower, col_upper, objective;
};

struct ClpAnswer {
  enum class Kind { kOptimal, kInfeasible, kNothingProven } kind = Kind::kNothingProven;
  Eigen::VectorXd x;  // the maximiser (kOptimal)
};

enum class ClpSettings {
  kOracle,            // tight tolerances, no scaling, the better of the primal and dual simplex
  kAsTheWorkerRanIt,  // the former production code: the primal simplex with CLP's defaults
};

// The programme solved by CLP with these settings. As the oracle: tight tolerances, no
// scaling, its primal and its dual simplex both, and the better optimum at a feasible point.
ClpAnswer clpMaximise(const ClpProgramme& programme, ClpSettings settings);

tactile_grasp_controller::core::ForceClosureResult clpForceClosure(
    const std::vector<Contact>& contacts, const FrictionModel& friction,
    ClpSettings settings = ClpSettings::kOracle);

}  // namespace tgc_test
