// The load cells' injected faults, as both plants and the fake hardware use them.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "tactile_grasp_controller/core/load_cells.h"

namespace core = tactile_grasp_controller::core;
using core::LoadCellFault;
using core::LoadCells;

namespace {

core::LoadCellConfig quiet() {
  core::LoadCellConfig c;  // 100 Hz, 10 ms
  c.noise_std = {0.0, 0.0};
  c.quantum = 0.0;
  return c;
}

// Runs the cells from `from` to `to` s in 1 ms steps with forces 1 N and 2 N.
void run(LoadCells& cells, double from, double to) {
  for (double t = from; t < to - 1e-9; t += 0.001) cells.update(t, 0.0005, {1.0, 2.0});
}

}  // namespace

TEST(LoadCellFaults, StaleKeepsTheLastValueAndStampWhileTheOtherCellGoesOn) {
  LoadCells cells(quiet(), 1);
  run(cells, 0.0, 0.1);
  const auto before = cells.sample(0);
  cells.setFault(0, LoadCellFault::kStale);
  run(cells, 0.1, 0.3);
  EXPECT_EQ(cells.sample(0).stamp, before.stamp);
  EXPECT_EQ(cells.sample(0).force, before.force);
  EXPECT_GT(cells.sample(1).stamp, before.stamp + 0.15);
  cells.setFault(0, LoadCellFault::kNone);  // healed: the next sample comes through
  run(cells, 0.3, 0.35);
  EXPECT_GT(cells.sample(0).stamp, 0.3);
  EXPECT_DOUBLE_EQ(cells.sample(0).force, 1.0);
}

TEST(LoadCellFaults, StuckKeepsTheValueWithNewStamps) {
  LoadCells cells(quiet(), 1);
  run(cells, 0.0, 0.1);
  cells.setFault(1, LoadCellFault::kStuck);
  for (double t = 0.1; t < 0.3; t += 0.001) cells.update(t, 0.0005, {1.0, 5.0});
  EXPECT_DOUBLE_EQ(cells.sample(1).force, 2.0);  // not the 5 N it is pressed with
  EXPECT_GT(cells.sample(1).stamp, 0.25);
}

TEST(LoadCellFaults, NanAndBiasActOnEveryNewSample) {
  LoadCells cells(quiet(), 1);
  cells.setFault(0, LoadCellFault::kNan);
  cells.setFault(1, LoadCellFault::kBias, -0.5);
  run(cells, 0.0, 0.1);
  EXPECT_TRUE(std::isnan(cells.sample(0).force));
  EXPECT_GT(cells.sample(0).stamp, 0.05);
  EXPECT_DOUBLE_EQ(cells.sample(1).force, 1.5);
  EXPECT_EQ(cells.fault(1), LoadCellFault::kBias);
}

TEST(LoadCellFaults, ABadSensorOrBiasIsRefused) {
  LoadCells cells(quiet(), 1);
  EXPECT_THROW(cells.setFault(2, LoadCellFault::kStale), std::out_of_range);
  EXPECT_THROW(cells.setFault(-1, LoadCellFault::kNone), std::out_of_range);
  EXPECT_THROW(cells.setFault(0, LoadCellFault::kBias, NAN), std::invalid_argument);
  EXPECT_EQ(cells.fault(0), LoadCellFault::kNone);
}
