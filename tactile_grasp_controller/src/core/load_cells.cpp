#include "tactile_grasp_controller/core/load_cells.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tactile_grasp_controller::core {

LoadCells::LoadCells(const LoadCellConfig& config, std::uint32_t seed)
    : config_(config), rng_(seed) {}

void LoadCells::update(double time, double slack, const std::array<double, 2>& forces) {
  const auto& l = config_;
  if (time + slack >= next_sample_) {
    next_sample_ += 1.0 / l.rate;
    for (int f = 0; f < 2; ++f) {
      double value = forces[f] + l.bias_error[f] + l.noise_std[f] * normal_(rng_);
      if (l.quantum > 0) value = std::round(value / l.quantum) * l.quantum;
      if (pending_count_[f] < static_cast<int>(pending_[f].size())) {
        pending_[f][pending_count_[f]++] = {time + l.latency, {value, time}};
      }
    }
  }
  for (int f = 0; f < 2; ++f) {
    int kept = 0;
    for (int i = 0; i < pending_count_[f]; ++i) {
      if (pending_[f][i].available_at <= time + 1e-12) {
        deliver(f, pending_[f][i].sample);
      } else {
        pending_[f][kept++] = pending_[f][i];
      }
    }
    pending_count_[f] = kept;
  }
}

void LoadCells::deliver(int sensor, const TactileSample& sample) {
  auto& out = published_[sensor];
  switch (fault_[sensor]) {
    case LoadCellFault::kStale:
      return;  // lost on the way
    case LoadCellFault::kStuck:
      out.stamp = sample.stamp;
      return;
    case LoadCellFault::kNan:
      out = {std::numeric_limits<double>::quiet_NaN(), sample.stamp};
      return;
    case LoadCellFault::kBias:
      out = {sample.force + fault_value_[sensor], sample.stamp};
      return;
    case LoadCellFault::kNone:
      out = sample;
      return;
  }
}

void LoadCells::setFault(int sensor, LoadCellFault fault, double value) {
  if (sensor < 0 || sensor > 1) {
    throw std::out_of_range("load cell " + std::to_string(sensor) + ": 0 (left) or 1 (right)");
  }
  if (fault == LoadCellFault::kBias && !std::isfinite(value)) {
    throw std::invalid_argument("load cell bias fault: a finite value in N expected");
  }
  fault_[sensor] = fault;
  fault_value_[sensor] = fault == LoadCellFault::kBias ? value : 0.0;
}

}  // namespace tactile_grasp_controller::core
