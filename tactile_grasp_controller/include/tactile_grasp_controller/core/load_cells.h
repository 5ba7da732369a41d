// The two fingertip load cells as the driver publishes them, shared by both plants: sampled at
// `rate`, available `latency` later, with Gaussian noise, a residual bias, quantisation and
// injected faults. Allocates nothing after construction.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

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
// `value` N (a zero jump). The stamp faults of a driver's clock, each with the true value:
// kStampInfinite stamps +inf, kStampFuture stamps `value` s ahead (a clock jump), kStampRepeated
// keeps the stamp the fault found, kStampBackwards stamps `value` s behind.
enum class LoadCellFault {
  kNone,
  kStale,
  kStuck,
  kNan,
  kBias,
  kStampInfinite,
  kStampFuture,
  kStampRepeated,
  kStampBackwards
};

// "none", "stale", "stuck", "nan", "bias", "stamp_infinite", "stamp_future", "stamp_repeated",
// "stamp_backwards"; parse throws std::invalid_argument listing them.
const char* toString(LoadCellFault fault);
LoadCellFault parseLoadCellFault(const std::string& name);

class LoadCells {
 public:
  // The queue of samples in flight is sized from rate x latency here, so none is ever dropped.
  // Throws std::invalid_argument for a rate or latency that is not finite and positive (rate)
  // or non-negative (latency), or that would keep more than kMaxInFlight samples in flight.
  LoadCells(const LoadCellConfig& config, std::uint32_t seed);
  static constexpr double kMaxInFlight = 1e6;

  // At `time` (s), with the true normal forces (N): takes a sample when one is due (within
  // `slack` s of its schedule, half a physics step) and publishes those whose latency passed.
  // Throws std::invalid_argument for a time that is not finite or goes backwards, or a force
  // that is not finite (a plant's bug, not a sensor fault: faults are injected with setFault).
  void update(double time, double slack, const std::array<double, 2>& forces);

  // Throws std::out_of_range for a sensor other than 0 or 1.
  const TactileSample& sample(int sensor) const { return published_[checked(sensor)]; }
  std::size_t capacity() const { return pending_[0].size(); }  // samples in flight per cell

  // Throws std::out_of_range for a sensor other than 0 or 1, std::invalid_argument for a
  // value that is not finite (a bias, N) or not positive (a stamp offset, s).
  void setFault(int sensor, LoadCellFault fault, double value = 0.0);
  // setFault's check of the value, for a caller that validates before it hands the fault over.
  static void checkFault(LoadCellFault fault, double value);
  LoadCellFault fault(int sensor) const { return fault_[checked(sensor)]; }
  static int checked(int sensor);

 private:
  struct Pending {
    double available_at = 0.0;
    TactileSample sample;
  };

  LoadCellConfig config_;
  double next_sample_ = 0.0;
  std::array<TactileSample, 2> published_{};
  double last_time_ = -std::numeric_limits<double>::infinity();
  std::array<std::vector<Pending>, 2> pending_{};
  std::array<int, 2> pending_count_{0, 0};
  std::array<LoadCellFault, 2> fault_{LoadCellFault::kNone, LoadCellFault::kNone};
  std::array<double, 2> fault_value_{0.0, 0.0};

  void deliver(int sensor, const TactileSample& sample);
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace tactile_grasp_controller::core
