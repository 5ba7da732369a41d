// Enumerations shared by every part of the core: grasp phases, phase-III modes, contact
// detection and the force-closure predicate.
#pragma once

#include <cstdint>
#include <string>

namespace tactile_grasp_controller::core {

// The paper's three phases (Fig. 2). The numeric values are the ones published on the
// grasp-state topic, so they must stay stable.
enum class Phase : std::uint8_t {
  kTrajectory = 1,    // I: follow the trajectory open-loop
  kContact = 2,       // II: stop and hold, waiting for force closure
  kForceControl = 3,  // III: PI control of the normal forces
};

// What phase III does once the forces are reached.
enum class ForceControlMode : std::uint8_t {
  kHold = 0,    // keep holding the force until told otherwise
  kFinish = 1,  // report success once every sensor has settled on its goal
};

// How force closure is decided when a new contact appears.
enum class ClosurePredicate : std::uint8_t {
  kGeometric = 0,   // grasp matrix + friction cones, solved as a linear programme
  kAllSensors = 1,  // every configured sensor is in contact
  kSubsets = 2,     // every sensor of at least one configured subset is in contact
};

// How a sensor's first touch is found (ContactDetector).
enum class ContactDetection : std::uint8_t {
  kThreshold = 0,  // the paper's: contact_samples consecutive samples above f_theta
  kCusum = 1,      // a CUSUM designed from noise_sigma and a false-alarm budget (cusum.h)
};

// When FINISH counts a sensor as settled on its goal.
enum class SettleCriterion : std::uint8_t {
  kEachCycle = 0,  // every cycle's latest sample within goal_tolerance for settle_time
  kWindow = 1,     // over the last settle_time of new samples: mean within goal_tolerance of
                   // the goal and standard deviation at most goal_tolerance
};

// When phase III holds the object where force closure found it (drift compensation,
// object_frame.h). Holding the object leaves the forces as unequal as the table holds them,
// which FINISH's per-sensor goals may not accept, so by default it acts in HOLD only.
enum class DriftCompensation : std::uint8_t {
  kNone = 0,    // the paper's: each contact's force alone, the object goes where pushed
  kHold = 1,    // in HOLD mode
  kAlways = 2,  // in HOLD and FINISH
};

// Contact model used in the grasp matrix.
enum class ContactModel : std::uint8_t {
  kSoftFinger = 0,         // the paper's B: three forces and the torsion about the normal
  kPointWithFriction = 1,  // three forces, no torsion
};

const char* toString(Phase phase);
const char* toString(ForceControlMode mode);
const char* toString(ClosurePredicate predicate);
const char* toString(ContactModel model);
const char* toString(ContactDetection detection);
const char* toString(SettleCriterion criterion);
const char* toString(DriftCompensation drift);

// Parsing from the names used in YAML and services; throw std::invalid_argument naming the
// accepted values.
ForceControlMode parseForceControlMode(const std::string& text);
ClosurePredicate parseClosurePredicate(const std::string& text);
ContactModel parseContactModel(const std::string& text);
ContactDetection parseContactDetection(const std::string& text);
SettleCriterion parseSettleCriterion(const std::string& text);
DriftCompensation parseDriftCompensation(const std::string& text);

}  // namespace tactile_grasp_controller::core
