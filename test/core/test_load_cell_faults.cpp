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

TEST(LoadCellFaults, StampFaultsCarryTheTrueValueWithABadStamp) {
  LoadCells cells(quiet(), 1);
  run(cells, 0.0, 0.1);
  const double found = cells.sample(0).stamp;
  cells.setFault(0, LoadCellFault::kStampInfinite);
  run(cells, 0.1, 0.12);
  EXPECT_TRUE(std::isinf(cells.sample(0).stamp));
  EXPECT_DOUBLE_EQ(cells.sample(0).force, 1.0);
  cells.setFault(0, LoadCellFault::kStampFuture, 100.0);
  run(cells, 0.12, 0.14);
  EXPECT_NEAR(cells.sample(0).stamp, 100.0 + 0.12, 0.02);
  cells.setFault(0, LoadCellFault::kStampBackwards, 1.0);
  run(cells, 0.14, 0.16);
  EXPECT_NEAR(cells.sample(0).stamp, 0.14 - 1.0, 0.02);
  cells.setFault(0, LoadCellFault::kNone);
  run(cells, 0.16, 0.18);
  const double before_repeat = cells.sample(0).stamp;
  EXPECT_GT(before_repeat, found);
  cells.setFault(0, LoadCellFault::kStampRepeated);
  run(cells, 0.18, 0.3);
  EXPECT_EQ(cells.sample(0).stamp, before_repeat);
  EXPECT_GT(cells.sample(1).stamp, 0.25);  // the other cell goes on
}

TEST(LoadCellFaults, StampOffsetsMustBePositiveAndNamesRoundTrip) {
  LoadCells cells(quiet(), 1);
  EXPECT_THROW(cells.setFault(0, LoadCellFault::kStampFuture, 0.0), std::invalid_argument);
  EXPECT_THROW(cells.setFault(0, LoadCellFault::kStampBackwards, -1.0), std::invalid_argument);
  EXPECT_THROW(cells.setFault(0, LoadCellFault::kStampFuture, INFINITY), std::invalid_argument);
  EXPECT_EQ(cells.fault(0), LoadCellFault::kNone);
  for (auto fault :
       {LoadCellFault::kNone, LoadCellFault::kStale, LoadCellFault::kStuck, LoadCellFault::kNan,
        LoadCellFault::kBias, LoadCellFault::kStampInfinite, LoadCellFault::kStampFuture,
        LoadCellFault::kStampRepeated, LoadCellFault::kStampBackwards}) {
    EXPECT_EQ(core::parseLoadCellFault(core::toString(fault)), fault);
  }
  EXPECT_THROW(core::parseLoadCellFault("late"), std::invalid_argument);
}

TEST(LoadCells, NoSampleIsDroppedAtAThousandHertzAndATenthOfASecond) {
  // Before: 64 samples in flight at most, the rest dropped without a word (576 of ~900).
  auto config = quiet();
  config.rate = 1000.0;
  config.latency = 0.1;
  LoadCells cells(config, 1);
  EXPECT_GE(cells.capacity(), 101u);
  int published = 0;
  double last = -1.0;
  for (int i = 0; i < 10000; ++i) {  // 1 s in 0.1 ms physics steps
    cells.update(i * 1e-4, 0.5e-4, {1.0, 2.0});
    if (cells.sample(0).stamp != last) {
      last = cells.sample(0).stamp;
      ++published;
    }
  }
  EXPECT_NEAR(published, 900, 2);
}

TEST(LoadCells, ARateLatencyTimeOrForceTheyCannotServeIsRefused) {
  auto config = quiet();
  config.rate = 0.0;
  EXPECT_THROW(LoadCells(config, 1), std::invalid_argument);
  config.rate = 100.0;
  config.latency = NAN;
  EXPECT_THROW(LoadCells(config, 1), std::invalid_argument);
  config.rate = 1e9;
  config.latency = 10.0;
  EXPECT_THROW(LoadCells(config, 1), std::invalid_argument);
  LoadCells cells(quiet(), 1);
  cells.update(0.5, 0.0, {0.0, 0.0});
  EXPECT_THROW(cells.update(0.4, 0.0, {0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(cells.update(0.6, 0.0, {NAN, 0.0}), std::invalid_argument);
  EXPECT_THROW(cells.sample(2), std::out_of_range);
}

TEST(LoadCells, AJumpInTimeSkipsTheSamplesItPassedOver) {
  LoadCells cells(quiet(), 1);  // 100 Hz, 10 ms
  cells.update(0.0, 0.0005, {1.0, 2.0});
  cells.update(5.0, 0.0005, {1.0, 2.0});  // 5 s not simulated
  for (int i = 1; i <= 100; ++i) cells.update(5.0 + i * 0.001, 0.0005, {1.0, 2.0});
  EXPECT_NEAR(cells.sample(0).stamp, 5.08, 0.011);  // sampling goes on at 100 Hz from 5 s
  EXPECT_THROW(cells.update(5.2, 0.02, {1.0, 2.0}), std::invalid_argument);  // slack > period
  EXPECT_THROW(cells.update(5.2, NAN, {1.0, 2.0}), std::invalid_argument);
}
