#include "tactile_grasp_controller/core/cusum.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace tactile_grasp_controller::core {

double cusumAverageRunLength(double mean, double sigma, double drift, double threshold) {
  const double d = (mean - drift) / sigma;
  const double b = threshold / sigma + 1.166;
  if (std::abs(d) < 1e-9) return b * b;
  return (std::exp(-2.0 * d * b) + 2.0 * d * b - 1.0) / (2.0 * d * d);
}

CusumDesign designCusum(double sigma, double min_force, double rate, double false_alarms_per_hour) {
  auto positive = [](const char* name, double value) {
    if (!(std::isfinite(value) && value > 0.0)) {
      throw std::invalid_argument(std::string(name) + " must be a finite number > 0");
    }
  };
  positive("noise_sigma", sigma);
  positive("contact_min_force", min_force);
  positive("sensor_rate", rate);
  positive("false_alarms_per_hour", false_alarms_per_hour);

  CusumDesign design;
  design.drift = 0.5 * min_force;
  const double wanted = rate * 3600.0 / false_alarms_per_hour;
  // The run length grows monotonically with the threshold: bisect on it.
  double low = 0.0;
  double high = sigma;
  while (cusumAverageRunLength(0.0, sigma, design.drift, high) < wanted && high < 1e6 * sigma) {
    high *= 2.0;
  }
  for (int i = 0; i < 200 && high - low > 1e-12 * sigma; ++i) {
    const double mid = 0.5 * (low + high);
    (cusumAverageRunLength(0.0, sigma, design.drift, mid) < wanted ? low : high) = mid;
  }
  design.threshold = high;
  design.false_alarm_arl = cusumAverageRunLength(0.0, sigma, design.drift, high);
  design.delay = cusumAverageRunLength(min_force, sigma, design.drift, high);
  return design;
}

}  // namespace tactile_grasp_controller::core
