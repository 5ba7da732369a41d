#include "tactile_grasp_controller/core/load_cells.h"

#include <cmath>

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
        published_[f] = pending_[f][i].sample;
      } else {
        pending_[f][kept++] = pending_[f][i];
      }
    }
    pending_count_[f] = kept;
  }
}

}  // namespace tactile_grasp_controller::core
