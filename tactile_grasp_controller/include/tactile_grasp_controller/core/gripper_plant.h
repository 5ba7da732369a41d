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

namespace tactile_grasp_controller::core {

struct FingerServoConfig {
  double stiffness = 1000.0;              // N/m, position gain of the servo
  double damping_ratio = 1.0;             // 1, of the servo around the finger's mass
  double finger_mass = 0.05;              // kg, effective moving mass
  double max_velocity = 0.05;             // m/s
  double max_effort = 15.0;               // N, peak effort
  double continuous_effort = 6.0;         // N, what the current protection falls back to
  double overload_time = 2.0;             // s above continuous_effort before protection acts
  double protection_time_constant = 0.5;  // s, decay of the effort limit once it acts
  double lower_limit = 0.0;               // m
  double upper_limit = 0.045;             // m
};

struct LoadCellConfig {
  double rate = 100.0;    // Hz
  double latency = 0.01;  // s, acquisition to availability
  // N, Gaussian noise after bias compensation: Table I's sigma (0.00459 and 0.00367 raw) with
  // raw-to-newton scale 0.21 / 0.03322 (f_theta at the largest unloaded raw reading).
  std::array<double, 2> noise_std{0.029, 0.023};
  std::array<double, 2> bias_error{0.0, 0.0};  // N, residual bias after calibration
  double quantum = 0.001;                      // N, resolution of the published value (0: none)
};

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

  // Advance by dt holding the commands (m, joint positions).
  void step(double dt, double command_left, double command_right);

  // External force on the object along +y (N), e.g. a person pushing it; held until changed.
  void setExternalForce(double force) { external_force_ = force; }

  double time() const { return time_; }
  double position(int finger) const { return fingers_[finger].q; }
  double velocity(int finger) const { return fingers_[finger].v; }
  double effort(int finger) const { return fingers_[finger].effort; }             // N, servo
  double effortLimit(int finger) const { return fingers_[finger].effort_limit; }  // N
  double contactForce(int finger) const { return contact_force_[finger]; }        // N, true
  const TactileSample& sample(int finger) const { return published_[finger]; }

  double objectPosition() const { return object_y_; }  // m, centre along y
  double objectDisplacement() const { return object_y_ - config_.object.offset; }
  double plasticDeformation() const { return plastic_; }                      // m, of the diameter
  double restDiameter() const { return config_.object.diameter - plastic_; }  // after release
  double gap() const;  // m, between the sensing surfaces

 private:
  struct Finger {
    double q = 0.0, v = 0.0;
    double effort = 0.0;
    double effort_limit = 0.0;
    double overload = 0.0;  // s of accumulated overload
  };
  struct Pending {
    double available_at = 0.0;
    TactileSample sample;
  };

  void physicsStep(double h, const std::array<double, 2>& command);
  void sampleSensors();

  PlantConfig config_;
  std::array<Finger, 2> fingers_;
  std::array<double, 2> contact_force_{0.0, 0.0};
  std::array<double, 2> penetration_{0.0, 0.0};
  double object_y_ = 0.0, object_v_ = 0.0;
  double plastic_ = 0.0;
  double external_force_ = 0.0;
  double time_ = 0.0;
  double next_sample_ = 0.0;
  std::array<TactileSample, 2> published_{};
  std::array<std::array<Pending, 64>, 2> pending_{};
  std::array<int, 2> pending_count_{0, 0};
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace tactile_grasp_controller::core
