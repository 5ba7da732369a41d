// The simulated TIAGo gripper: the fake hardware of the ros_control tests and the "robot" of
// the simulation. Everything the controller is sensitive to is modelled: contact onset through
// elastic fingertip contacts, position servos with finite bandwidth, velocity and effort limits
// and the low-level current protection the paper observed, load cells that are slow, late,
// noisy and quantised, and an object standing on a table with Coulomb friction, stiffness,
// damping and an elastic limit beyond which it deforms for good.
//
// Frame: the gripper frame of urdf/tiago_tactile_gripper.urdf. The left finger's sensing
// surface is at y = +(q_left + finger_offset), the right one's at y = -(q_right + finger_offset);
// q = 0 is closed. The object moves along y only (the closing direction).
//
// Not real-time code in the strict sense, but step() allocates nothing.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>

#include "tactile_grasp_controller/core/contact_detector.h"
#include "tactile_grasp_controller/core/finger_servo.h"
#include "tactile_grasp_controller/core/load_cells.h"

namespace tactile_grasp_controller::core {

struct ObjectConfig {
  double mass = 0.049;            // kg
  double diameter = 0.051;        // m, unloaded
  double stiffness = 1000.0;      // N/m, per contact: one finger's force per metre of indentation
  double damping = 2.0;           // N s/m, per contact
  double elastic_limit = 0.004;   // m of diameter compression where permanent deformation begins
  double hardening = 0.2;         // 1, tangent stiffness after yield as a fraction of stiffness
  double static_friction = 0.5;   // 1, mu_s against the table
  double kinetic_friction = 0.4;  // 1, mu_k against the table, <= mu_s
  double offset = 0.0;            // m, initial centre, + towards the left finger
};

struct PlantConfig {
  FingerServoConfig servo;
  LoadCellConfig load_cell;
  ObjectConfig object;
  bool with_object = true;
  double finger_offset = 0.005;  // m, sensing surface beyond the joint position
  double physics_dt = 1e-4;      // s, integration step (commands are held between steps)
  double gravity = 9.81;         // m/s^2
  std::uint32_t seed = 1;        // every noise term draws from this seed
};

// Thrown by the plant's constructor; what() names the field.
class InvalidPlantConfig : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

void validatePlantConfig(const PlantConfig& config, double q0_left, double q0_right);

class GripperPlant {
 public:
  GripperPlant(const PlantConfig& config, double q0_left, double q0_right);

  // Advance by dt holding the commands (m, joint positions). Throws std::invalid_argument for
  // a dt that is not finite, not positive or above kMaxStep (bounded work per call: call it
  // again), or a command that is not finite; the plant is then unchanged.
  void step(double dt, double command_left, double command_right);
  static constexpr double kMaxStep = 10.0;       // s
  static constexpr double kMaxSubsteps = 1.0e6;  // physics steps per call

  // External force on the object along +y (N), e.g. a person pushing it; held until changed.
  // Throws std::invalid_argument for a force that is not finite.
  void setExternalForce(double force);

  // Every finger index is checked: std::out_of_range names 0 (left) and 1 (right).
  double time() const { return time_; }
  double position(int finger) const { return fingers_[checked(finger)].q; }
  double velocity(int finger) const { return fingers_[checked(finger)].v; }
  double effort(int finger) const { return servos_[checked(finger)].lastEffort(); }  // N, servo
  double effortLimit(int finger) const { return servos_[checked(finger)].effortLimit(); }  // N
  double contactForce(int finger) const { return contact_force_[checked(finger)]; }  // N, true
  const TactileSample& sample(int finger) const { return load_cells_.sample(finger); }
  // A fault of the load cell's chain (LoadCells::setFault, same errors).
  void setSensorFault(int finger, LoadCellFault fault, double value = 0.0) {
    load_cells_.setFault(finger, fault, value);
  }

  double objectPosition() const { return object_y_; }  // m, centre along y
  double objectDisplacement() const { return object_y_ - config_.object.offset; }
  double plasticDeformation() const { return plastic_; }                      // m, of the diameter
  double restDiameter() const { return config_.object.diameter - plastic_; }  // after release
  double gap() const;  // m, between the sensing surfaces

 private:
  struct Finger {
    double q = 0.0, v = 0.0;
  };

  static int checked(int finger);
  void physicsStep(double h, const std::array<double, 2>& command);

  PlantConfig config_;
  std::array<Finger, 2> fingers_;
  std::array<FingerServo, 2> servos_;
  LoadCells load_cells_;
  std::array<double, 2> contact_force_{0.0, 0.0};
  std::array<double, 2> penetration_{0.0, 0.0};
  double object_y_ = 0.0, object_v_ = 0.0;
  double plastic_ = 0.0;
  double external_force_ = 0.0;
  double time_ = 0.0;
};

}  // namespace tactile_grasp_controller::core
