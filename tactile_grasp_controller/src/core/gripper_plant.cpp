#include "tactile_grasp_controller/core/gripper_plant.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tactile_grasp_controller::core {
namespace {

void require(bool ok, const std::string& field, double value, const std::string& rule) {
  if (ok && std::isfinite(value)) return;
  std::ostringstream out;
  out << "plant configuration: " << field << " = " << value << " " << rule;
  throw InvalidPlantConfig(out.str());
}

}  // namespace

void validatePlantConfig(const PlantConfig& c, double q0_left, double q0_right) {
  const auto& s = c.servo;
  require(s.stiffness > 0, "servo.stiffness", s.stiffness, "must be > 0 N/m");
  require(s.damping_ratio >= 0, "servo.damping_ratio", s.damping_ratio, "must be >= 0");
  require(s.finger_mass > 0, "servo.finger_mass", s.finger_mass, "must be > 0 kg");
  require(s.max_velocity > 0, "servo.max_velocity", s.max_velocity, "must be > 0 m/s");
  require(s.max_effort > 0, "servo.max_effort", s.max_effort, "must be > 0 N");
  require(s.continuous_effort > 0 && s.continuous_effort <= s.max_effort, "servo.continuous_effort",
          s.continuous_effort, "must be in (0, max_effort]");
  require(s.overload_time >= 0, "servo.overload_time", s.overload_time, "must be >= 0 s");
  require(s.protection_time_constant > 0, "servo.protection_time_constant",
          s.protection_time_constant, "must be > 0 s");
  require(s.upper_limit > s.lower_limit, "servo.upper_limit", s.upper_limit,
          "must be above servo.lower_limit");
  require(q0_left >= s.lower_limit && q0_left <= s.upper_limit, "q0_left", q0_left,
          "must be within the joint limits");
  require(q0_right >= s.lower_limit && q0_right <= s.upper_limit, "q0_right", q0_right,
          "must be within the joint limits");

  const auto& l = c.load_cell;
  require(l.rate > 0 && l.rate <= 10000, "load_cell.rate", l.rate, "must be in (0, 10000] Hz");
  require(l.latency >= 0 && l.latency < 0.5, "load_cell.latency", l.latency,
          "must be in [0, 0.5) s");
  for (int f = 0; f < 2; ++f) {
    require(l.noise_std[f] >= 0, "load_cell.noise_std[" + std::to_string(f) + "]", l.noise_std[f],
            "must be >= 0 N");
    require(std::abs(l.bias_error[f]) < 100, "load_cell.bias_error[" + std::to_string(f) + "]",
            l.bias_error[f], "must be finite and below 100 N");
  }
  require(l.quantum >= 0, "load_cell.quantum", l.quantum, "must be >= 0 N");

  require(c.finger_offset >= 0, "finger_offset", c.finger_offset, "must be >= 0 m");
  require(c.physics_dt > 0 && c.physics_dt <= 1e-3, "physics_dt", c.physics_dt,
          "must be in (0, 0.001] s");
  require(c.gravity >= 0, "gravity", c.gravity, "must be >= 0 m/s^2");
  if (!c.with_object) return;

  const auto& o = c.object;
  require(o.mass > 0, "object.mass", o.mass, "must be > 0 kg");
  require(o.diameter > 0, "object.diameter", o.diameter, "must be > 0 m");
  const double opening = 2.0 * (s.upper_limit + c.finger_offset);
  require(o.diameter < opening, "object.diameter", o.diameter,
          "is wider than the gripper's opening of " + std::to_string(opening) + " m");
  require(o.stiffness > 0, "object.stiffness", o.stiffness, "must be > 0 N/m");
  require(o.damping >= 0, "object.damping", o.damping, "must be >= 0 N s/m");
  require(o.elastic_limit > 0, "object.elastic_limit", o.elastic_limit, "must be > 0 m");
  require(o.hardening > 0 && o.hardening < 1, "object.hardening", o.hardening, "must be in (0, 1)");
  require(o.static_friction >= 0, "object.static_friction", o.static_friction, "must be >= 0");
  require(o.kinetic_friction >= 0 && o.kinetic_friction <= o.static_friction,
          "object.kinetic_friction", o.kinetic_friction, "must be in [0, static_friction]");
  // Both fingers must start clear of the object.
  const double left_clear = q0_left + c.finger_offset - (o.offset + o.diameter / 2);
  const double right_clear = q0_right + c.finger_offset - (o.diameter / 2 - o.offset);
  require(left_clear > 0, "object.offset", o.offset, "puts the object into the open left finger");
  require(right_clear > 0, "object.offset", o.offset, "puts the object into the open right finger");
}

GripperPlant::GripperPlant(const PlantConfig& config, double q0_left, double q0_right)
    // Checked before any member is built from it.
    : config_((validatePlantConfig(config, q0_left, q0_right), config)),
      servos_{FingerServo(config.servo), FingerServo(config.servo)},
      load_cells_(config.load_cell, config.seed) {
  fingers_[0].q = q0_left;
  fingers_[1].q = q0_right;
  object_y_ = config.object.offset;
}

double GripperPlant::gap() const {
  return fingers_[0].q + fingers_[1].q + 2.0 * config_.finger_offset;
}

int GripperPlant::checked(int finger) {
  if (finger < 0 || finger > 1) {
    throw std::out_of_range("finger " + std::to_string(finger) + ": 0 (left) or 1 (right)");
  }
  return finger;
}

void GripperPlant::setExternalForce(double force) {
  if (!std::isfinite(force)) throw std::invalid_argument("external force must be finite (N)");
  external_force_ = force;
}

void GripperPlant::step(double dt, double command_left, double command_right) {
  if (!std::isfinite(dt) || !(dt > 0.0) || dt > kMaxStep) {
    std::ostringstream out;
    out << "plant step: dt = " << dt << " s must be in (0, " << kMaxStep
        << "] s (for a longer time, call step again)";
    throw std::invalid_argument(out.str());
  }
  if (!std::isfinite(command_left) || !std::isfinite(command_right)) {
    throw std::invalid_argument("plant step: command_left and command_right must be finite (m)");
  }
  if (dt / config_.physics_dt > kMaxSubsteps) {
    std::ostringstream out;
    out << "plant step: dt = " << dt << " s is more than " << kMaxSubsteps << " physics steps of "
        << config_.physics_dt << " s (call step again)";
    throw std::invalid_argument(out.str());
  }
  const std::array<double, 2> command{command_left, command_right};
  const int substeps = std::max(1, static_cast<int>(std::lround(dt / config_.physics_dt)));
  const double h = dt / substeps;
  for (int i = 0; i < substeps; ++i) {
    // The load cells see the state at time_, before it advances; half a physics step of
    // slack samples on the step nearest the schedule despite rounding.
    load_cells_.update(time_, 0.5 * config_.physics_dt, contact_force_);
    physicsStep(h, command);
    time_ += h;
  }
}

void GripperPlant::physicsStep(double h, const std::array<double, 2>& command) {
  const auto& s = config_.servo;
  const auto& o = config_.object;

  // Contacts: elastic penetration of each sensing surface into the object. The stiffness is
  // per contact, as the paper's k relates one finger's displacement to its force; the
  // diameter, squeezed by two contacts in series, is half as stiff.
  const double radius = (o.diameter - plastic_) / 2.0;
  const double left_surface = fingers_[0].q + config_.finger_offset;
  const double right_surface = -(fingers_[1].q + config_.finger_offset);
  std::array<double, 2> penetration{0.0, 0.0};
  if (config_.with_object) {
    penetration[0] = object_y_ + radius - left_surface;
    penetration[1] = right_surface - (object_y_ - radius);
  }
  const double k_contact = o.stiffness;
  const double c_contact = o.damping;
  for (int f = 0; f < 2; ++f) {
    if (penetration[f] <= 0.0) {
      contact_force_[f] = 0.0;
    } else {
      const double rate = (penetration[f] - penetration_[f]) / h;
      contact_force_[f] = std::max(0.0, k_contact * penetration[f] + c_contact * rate);
    }
    penetration_[f] = std::max(0.0, penetration[f]);
  }

  // Permanent deformation: the squeeze (the smaller of the two forces) above the hardening
  // yield force flattens the object until the yield force matches it again.
  if (config_.with_object && contact_force_[0] > 0.0 && contact_force_[1] > 0.0) {
    const double squeeze = std::min(contact_force_[0], contact_force_[1]);
    const double diameter_stiffness = 0.5 * o.stiffness;
    const double hardening = o.hardening * diameter_stiffness / (1.0 - o.hardening);
    const double yield = diameter_stiffness * o.elastic_limit + hardening * plastic_;
    if (squeeze > yield) plastic_ += (squeeze - yield) / (diameter_stiffness + hardening);
  }

  // Fingers: mass driven by the servo and pushed open by the contact.
  for (int f = 0; f < 2; ++f) {
    auto& finger = fingers_[f];
    const double effort = servos_[f].effort(h, command[f], finger.q, finger.v);
    finger.v += h * (effort + contact_force_[f]) / s.finger_mass;
    finger.v = servos_[f].limitVelocity(finger.v);
    finger.q += h * finger.v;
    if (finger.q < s.lower_limit || finger.q > s.upper_limit) {
      finger.q = std::clamp(finger.q, s.lower_limit, s.upper_limit);
      finger.v = 0.0;
    }
  }

  if (!config_.with_object) return;
  // The object: pushed by the fingers and the external force, held by Coulomb friction.
  const double normal = o.mass * config_.gravity;
  const double applied = contact_force_[1] - contact_force_[0] + external_force_;
  if (object_v_ == 0.0 && std::abs(applied) <= o.static_friction * normal) return;  // sticks
  const double direction =
      object_v_ != 0.0 ? (object_v_ > 0 ? 1.0 : -1.0) : (applied > 0 ? 1.0 : -1.0);
  const double friction = -direction * o.kinetic_friction * normal;
  const double v = object_v_ + h * (applied + friction) / o.mass;
  // Friction stops the object rather than reversing it.
  object_v_ = (v * direction < 0.0) ? 0.0 : v;
  object_y_ += h * object_v_;
}

}  // namespace tactile_grasp_controller::core
