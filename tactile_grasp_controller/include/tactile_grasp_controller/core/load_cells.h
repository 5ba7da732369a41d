// The two fingertip load cells as the driver publishes them, shared by both plants: sampled at
// `rate`, available `latency` later, with Gaussian noise, a residual bias, quantisation and
// injected faults. Allocates nothing after construction.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "tactile_grasp_controller/core/contact_detector.h"

namespace tactile_grasp_controller::core {

struct LoadCellConfig {
  double rate = 100.0;    // Hz
  double latency = 0.01;  // s, acquisition to availability
  // N, Gaussian noise after bias compensation: Table I's sigma (0.00459 and 0.00367 raw) with
  // raw-to-newton scale 0.21 / 0.03322 (f_theta at the largest unloaded raw reading).
  std::array<double, 2> noise_std{0.029, 0.023};
  std::array<double, 2> bias_error{0.0, 0.0};  // N, residual bias after calibration
  double quantum = 0.001;                      // N, resolution of the published value (0: none)
};

// What a broken sensor chain does to a cell's published samples, from the next sample on:
// kStale publishes nothing (the last value and stamp stay: a dropout, an unplugged cable),
// kStuck keeps the last value with new stamps (a frozen ADC), kNan publishes NaN, kBias adds
// `value` N (a zero jump).
enum class LoadCellFault { kNone, kStale, kStuck, kNan, kBias };

class LoadCells {
 public:
  LoadCells(const LoadCellConfig& config, std::uint32_t seed);

  // At `time` (s), with the true normal forces (N): takes a sample when one is due (within
  // `slack` s of its schedule, half a physics step) and publishes those whose latency passed.
  void update(double time, double slack, const std::array<double, 2>& forces);

  const TactileSample& sample(int sensor) const { return published_[sensor]; }

  // Throws std::out_of_range for a sensor other than 0 or 1, std::invalid_argument for a
  // non-finite bias.
  void setFault(int sensor, LoadCellFault fault, double value = 0.0);
  LoadCellFault fault(int sensor) const { return fault_.at(sensor); }

 private:
  struct Pending {
    double available_at = 0.0;
    TactileSample sample;
  };

  LoadCellConfig config_;
  double next_sample_ = 0.0;
  std::array<TactileSample, 2> published_{};
  std::array<std::array<Pending, 64>, 2> pending_{};
  std::array<int, 2> pending_count_{0, 0};
  std::array<LoadCellFault, 2> fault_{LoadCellFault::kNone, LoadCellFault::kNone};
  std::array<double, 2> fault_value_{0.0, 0.0};

  void deliver(int sensor, const TactileSample& sample);
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace tactile_grasp_controller::core
