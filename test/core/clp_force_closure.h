// The force-closure linear programme solved by COIN-OR CLP: the oracle of the real-time
// ForceClosureSolver in the tests and the "before" figure of the benchmark. It allocates.
#pragma once

#include <vector>

#include "tactile_grasp_controller/core/force_closure.h"

namespace tgc_test {

using tactile_grasp_controller::core::Contact;
using tactile_grasp_controller::core::FrictionModel;

enum class ClpSettings {
  kOracle,            // tight tolerances, no scaling, the better of the primal and dual simplex
  kAsTheWorkerRanIt,  // the former production code: the primal simplex with CLP's defaults
};

tactile_grasp_controller::core::ForceClosureResult clpForceClosure(
    const std::vector<Contact>& contacts, const FrictionModel& friction,
    ClpSettings settings = ClpSettings::kOracle);

}  // namespace tgc_test
