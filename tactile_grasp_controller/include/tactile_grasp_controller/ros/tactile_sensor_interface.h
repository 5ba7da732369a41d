// The hardware way in for tactile data: a RobotHW that reads its fingertip sensors in its own
// read() exposes each one as a TactileSensorHandle, and the controller reads the handles in the
// real-time loop (parameter `tactile_source: hardware`) instead of subscribing to a topic.
//
// A handle points at two values the RobotHW owns: the normal force in newtons and the ROS time
// (seconds) at which that value was acquired. The stamp advances only with a new sample, so the
// controller's staleness watchdog works on hardware exactly as it does on the topic.
#pragma once

#include <hardware_interface/internal/hardware_resource_manager.h>

#include <stdexcept>
#include <string>

namespace tactile_grasp_controller {

class TactileSensorHandle {
 public:
  TactileSensorHandle() = default;
  TactileSensorHandle(const std::string& name, const double* force, const double* stamp)
      : name_(name), force_(force), stamp_(stamp) {
    if (!force_ || !stamp_) {
      throw hardware_interface::HardwareInterfaceException("Cannot create tactile sensor handle '" +
                                                           name + "': null force or stamp pointer");
    }
  }

  const std::string& getName() const { return name_; }
  double getForce() const { return *force_; }  // N, along the sensor's contact normal
  double getStamp() const { return *stamp_; }  // s, ROS time of acquisition

 private:
  std::string name_;
  const double* force_ = nullptr;
  const double* stamp_ = nullptr;
};

// Read-only sensors: several controllers may read them, so nothing is claimed.
class TactileSensorInterface
    : public hardware_interface::HardwareResourceManager<TactileSensorHandle,
                                                         hardware_interface::DontClaimResources> {};

}  // namespace tactile_grasp_controller
