#include "tactile_grasp_controller/core/load_cells.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tactile_grasp_controller::core {

namespace {

constexpr LoadCellFault kFaults[] = {
    LoadCellFault::kNone,        LoadCellFault::kStale,         LoadCellFault::kStuck,
    LoadCellFault::kNan,         LoadCellFault::kBias,          LoadCellFault::kStampInfinite,
    LoadCellFault::kStampFuture, LoadCellFault::kStampRepeated, LoadCellFault::kStampBackwards};

}  // namespace

const char* toString(LoadCellFault fault) {
  switch (fault) {
    case LoadCellFault::kNone:
      return "none";
    case LoadCellFault::kStale:
      return "stale";
    case LoadCellFault::kStuck:
      return "stuck";
    case LoadCellFault::kNan:
      return "nan";
    case LoadCellFault::kBias:
      return "bias";
    case LoadCellFault::kStampInfinite:
      return "stamp_infinite";
    case LoadCellFault::kStampFuture:
      return "stamp_future";
    case LoadCellFault::kStampRepeated:
      return "stamp_repeated";
    case LoadCellFault::kStampBackwards:
      return "stamp_backwards";
  }
  return "unknown";
}

LoadCellFault parseLoadCellFault(const std::string& name) {
  std::string known;
  for (LoadCellFault fault : kFaults) {
    if (name == toString(fault)) return fault;
    known += std::string(known.empty() ? "" : ", ") + toString(fault);
  }
  throw std::invalid_argument("sensor fault '" + name + "': one of " + known);
}

LoadCells::LoadCells(const LoadCellConfig& config, std::uint32_t seed)
    : config_(config), rng_(seed) {
  if (!std::isfinite(config.rate) || !(config.rate > 0.0)) {
    throw std::invalid_argument("load cells: rate must be finite and above 0 Hz");
  }
  if (!std::isfinite(config.latency) || !(config.latency >= 0.0)) {
    throw std::invalid_argument("load cells: latency must be finite and at least 0 s");
  }
  // At most one sample per period is taken, each kept `latency`: rate x latency in flight, one
  // more for the schedule's slack and one for rounding.
  const double in_flight = std::ceil(config.rate * config.latency) + 2.0;
  if (in_flight > kMaxInFlight) {
    throw std::invalid_argument(
        "load cells: rate x latency would keep more than 10^6 samples "
        "in flight");
  }
  for (auto& pending : pending_) pending.resize(static_cast<std::size_t>(in_flight));
}

int LoadCells::checked(int sensor) {
  if (sensor < 0 || sensor > 1) {
    throw std::out_of_range("load cell " + std::to_string(sensor) + ": 0 (left) or 1 (right)");
  }
  return sensor;
}

void LoadCells::update(double time, double slack, const std::array<double, 2>& forces) {
  if (!std::isfinite(time) || time < last_time_) {
    throw std::invalid_argument("load cells: time must be finite and never go backwards");
  }
  if (!std::isfinite(forces[0]) || !std::isfinite(forces[1])) {
    throw std::invalid_argument("load cells: the true forces must be finite");
  }
  const auto& l = config_;
  if (!(slack >= 0.0 && slack < 1.0 / l.rate)) {
    throw std::invalid_argument("load cells: slack must be in [0, 1 / rate) s");
  }
  last_time_ = time;
  if (time + slack >= next_sample_) {
    next_sample_ += 1.0 / l.rate;
    // A jump in time (a long step) skips the samples it passed over: a DAQ does not sample
    // time that was not simulated, and the queue stays within rate x latency.
    if (next_sample_ <= time) next_sample_ = time + 1.0 / l.rate;
    for (int f = 0; f < 2; ++f) {
      double value = forces[f] + l.bias_error[f] + l.noise_std[f] * normal_(rng_);
      if (l.quantum > 0) value = std::round(value / l.quantum) * l.quantum;
      // Sized from rate x latency: full only if a sample came due twice in one period.
      if (pending_count_[f] == static_cast<int>(pending_[f].size())) {
        throw std::logic_error("load cells: more samples in flight than rate x latency allows");
      }
      pending_[f][pending_count_[f]++] = {time + l.latency, {value, time}};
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
    case LoadCellFault::kStampInfinite:
      out = {sample.force, std::numeric_limits<double>::infinity()};
      return;
    case LoadCellFault::kStampFuture:
      out = {sample.force, sample.stamp + fault_value_[sensor]};
      return;
    case LoadCellFault::kStampRepeated:
      out.force = sample.force;  // the stamp the fault found stays
      return;
    case LoadCellFault::kStampBackwards:
      out = {sample.force, sample.stamp - fault_value_[sensor]};
      return;
    case LoadCellFault::kNone:
      out = sample;
      return;
  }
}

void LoadCells::setFault(int sensor, LoadCellFault fault, double value) {
  checked(sensor);
  checkFault(fault, value);
  const bool offset =
      fault == LoadCellFault::kStampFuture || fault == LoadCellFault::kStampBackwards;
  fault_[sensor] = fault;
  fault_value_[sensor] = fault == LoadCellFault::kBias || offset ? value : 0.0;
}

void LoadCells::checkFault(LoadCellFault fault, double value) {
  if (fault == LoadCellFault::kBias && !std::isfinite(value)) {
    throw std::invalid_argument("load cell bias fault: a finite value in N expected");
  }
  const bool offset =
      fault == LoadCellFault::kStampFuture || fault == LoadCellFault::kStampBackwards;
  if (offset && !(std::isfinite(value) && value > 0.0)) {
    throw std::invalid_argument(std::string("load cell ") + toString(fault) +
                                " fault: a finite offset above 0 s expected");
  }
}

}  // namespace tactile_grasp_controller::core
