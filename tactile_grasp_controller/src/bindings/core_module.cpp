// pybind11 bindings of the core: parameters, the grasp controller and the simulated gripper, so
// that Python drives exactly the C++ code the robot runs. Vectors cross as Python lists
// (pybind11/stl.h); the module does not depend on numpy's C API.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>

#include "tactile_grasp_controller/core/contact_detector.h"
#include "tactile_grasp_controller/core/cusum.h"
#include "tactile_grasp_controller/core/grasp_controller.h"
#include "tactile_grasp_controller/core/gripper_plant.h"

namespace py = pybind11;
using namespace tactile_grasp_controller::core;

namespace {

Eigen::VectorXd toEigen(const std::vector<double>& values) {
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

std::vector<double> toList(const Eigen::VectorXd& values) {
  return {values.data(), values.data() + values.size()};
}

// The controller together with the vectors it needs, so update() takes plain lists.
class PyGraspController {
 public:
  PyGraspController(const GraspParameters& parameters, const std::string& urdf)
      : controller_(parameters, urdf),
        q_(static_cast<Eigen::Index>(parameters.joints.size())),
        trajectory_(q_.size()) {}

  void start(double now, const std::vector<double>& q, const std::vector<double>& command) {
    checkTime(now, 1.0);
    checkSize(q, "q_measured");
    if (command.empty()) {
      for (std::size_t j = 0; j < q.size(); ++j) {
        if (!std::isfinite(q[j])) {
          throw py::value_error("start: q_measured[" + std::to_string(j) +
                                "] is not finite (give q_command, what was last sent)");
        }
      }
      controller_.start(now, toEigen(q));
      return;
    }
    checkSize(command, "q_command");
    for (std::size_t j = 0; j < q.size(); ++j) {
      if (!std::isfinite(q[j]) && !std::isfinite(command[j])) {
        throw py::value_error("start: joint " + std::to_string(j) +
                              " has neither a finite q_measured nor a finite q_command");
      }
    }
    controller_.start(now, toEigen(q), toEigen(command));
  }
  // A joint state or a sample that is not a number is a fault the controller survives (it
  // holds); a clock, a period or a vector of the wrong size is a caller's error.
  std::vector<double> update(double now, double dt, const std::vector<double>& q,
                             const std::vector<double>& trajectory,
                             const std::vector<TactileSample>& samples) {
    checkTime(now, dt);
    checkSize(q, "q_measured");
    checkSize(trajectory, "q_trajectory");
    const auto sensors = controller_.parameters().sensors.size();
    if (samples.size() != sensors) {
      throw py::value_error("samples must have one per sensor (" + std::to_string(sensors) +
                            "), got " + std::to_string(samples.size()));
    }
    q_ = toEigen(q);
    trajectory_ = toEigen(trajectory);
    return toList(controller_.update(now, dt, q_, trajectory_, samples));
  }
  GraspController& controller() { return controller_; }

 private:
  static void checkTime(double now, double dt) {
    if (!std::isfinite(now)) throw py::value_error("now must be a finite time (s)");
    if (!std::isfinite(dt) || !(dt > 0.0)) {
      throw py::value_error("dt must be a finite period above 0 s, got " + std::to_string(dt));
    }
  }
  void checkSize(const std::vector<double>& v, const char* name) const {
    if (v.size() != static_cast<std::size_t>(q_.size())) {
      throw py::value_error(std::string(name) + " must have one value per controlled joint (" +
                            std::to_string(q_.size()) + ")");
    }
  }
  GraspController controller_;
  Eigen::VectorXd q_, trajectory_;
};

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "The middleware-agnostic core of tactile_grasp_controller.";

  py::enum_<Phase>(m, "Phase")
      .value("TRAJECTORY", Phase::kTrajectory)
      .value("CONTACT", Phase::kContact)
      .value("FORCE_CONTROL", Phase::kForceControl);
  py::enum_<ForceControlMode>(m, "ForceControlMode")
      .value("HOLD", ForceControlMode::kHold)
      .value("FINISH", ForceControlMode::kFinish);
  py::enum_<ClosurePredicate>(m, "ClosurePredicate")
      .value("GEOMETRIC", ClosurePredicate::kGeometric)
      .value("ALL_SENSORS", ClosurePredicate::kAllSensors)
      .value("SUBSETS", ClosurePredicate::kSubsets);
  py::enum_<ContactDetection>(m, "ContactDetection")
      .value("THRESHOLD", ContactDetection::kThreshold)
      .value("CUSUM", ContactDetection::kCusum);
  py::enum_<DriftCompensation>(m, "DriftCompensation")
      .value("NONE", DriftCompensation::kNone)
      .value("HOLD", DriftCompensation::kHold)
      .value("ALWAYS", DriftCompensation::kAlways);
  py::enum_<SettleCriterion>(m, "SettleCriterion")
      .value("EACH_CYCLE", SettleCriterion::kEachCycle)
      .value("WINDOW", SettleCriterion::kWindow);
  py::enum_<GraspOutcome>(m, "GraspOutcome")
      .value("RUNNING", GraspOutcome::kRunning)
      .value("SUCCEEDED", GraspOutcome::kSucceeded)
      .value("NOT_SETTLED", GraspOutcome::kNotSettled);
  m.attr("EVENT_CONTACT") = static_cast<std::uint32_t>(kEventContact);
  m.attr("EVENT_CONTACT_LOST") = static_cast<std::uint32_t>(kEventContactLost);
  m.attr("EVENT_FORCE_CLOSURE") = static_cast<std::uint32_t>(kEventForceClosure);
  m.attr("EVENT_CLOSURE_BROKEN") = static_cast<std::uint32_t>(kEventClosureBroken);
  m.attr("EVENT_GOAL_REACHED") = static_cast<std::uint32_t>(kEventGoalReached);
  m.attr("EVENT_SENSOR_STALE") = static_cast<std::uint32_t>(kEventSensorStale);
  m.attr("EVENT_OVERLOAD") = static_cast<std::uint32_t>(kEventOverload);

  py::register_exception<InvalidParameters>(m, "InvalidParameters", PyExc_ValueError);
  py::register_exception<KinematicsError>(m, "KinematicsError", PyExc_ValueError);
  py::register_exception<InvalidPlantConfig>(m, "InvalidPlantConfig", PyExc_ValueError);

  py::class_<TactileSample>(m, "TactileSample")
      .def(py::init<>())
      .def(py::init([](double force, double stamp) {
             return TactileSample{force, stamp};
           }),
           py::arg("force"), py::arg("stamp"))
      .def_readwrite("force", &TactileSample::force)
      .def_readwrite("stamp", &TactileSample::stamp);

  py::class_<ForceControlTuning>(m, "ForceControlTuning")
      .def(py::init<>())
      .def_readwrite("kp", &ForceControlTuning::kp)
      .def_readwrite("ki", &ForceControlTuning::ki)
      .def_readwrite("stiffness", &ForceControlTuning::stiffness)
      .def_readwrite("noise_threshold", &ForceControlTuning::noise_threshold)
      .def_readwrite("mode", &ForceControlTuning::mode);

  auto vector3 = [](const char* field) {
    return [field](const std::vector<double>& v) {
      if (v.size() != 3) throw py::value_error(std::string(field) + " needs three components");
      return Eigen::Vector3d(v[0], v[1], v[2]);
    };
  };
  py::class_<FixedOrigin>(m, "FixedOrigin")
      .def(py::init<>())
      .def(py::init([vector3](const std::vector<double>& xyz, const std::vector<double>& rpy) {
             return FixedOrigin{vector3("xyz")(xyz), vector3("rpy")(rpy)};
           }),
           py::arg("xyz"), py::arg("rpy") = std::vector<double>{0.0, 0.0, 0.0})
      .def_property(
          "xyz",
          [](const FixedOrigin& o) { return std::vector<double>(o.xyz.begin(), o.xyz.end()); },
          [vector3](FixedOrigin& o, const std::vector<double>& v) { o.xyz = vector3("xyz")(v); })
      .def_property(
          "rpy",
          [](const FixedOrigin& o) { return std::vector<double>(o.rpy.begin(), o.rpy.end()); },
          [vector3](FixedOrigin& o, const std::vector<double>& v) { o.rpy = vector3("rpy")(v); });

  py::class_<SensorParameters>(m, "SensorParameters")
      .def(py::init<>())
      .def_readwrite("name", &SensorParameters::name)
      .def_readwrite("frame", &SensorParameters::frame)
      .def_readwrite("parent", &SensorParameters::parent)
      .def_readwrite("origin", &SensorParameters::origin)
      .def_readwrite("goal_force", &SensorParameters::goal_force)
      .def_readwrite("max_force", &SensorParameters::max_force)
      .def_property(
          "normal_axis",
          [](const SensorParameters& s) {
            return std::vector<double>{s.normal_axis.x(), s.normal_axis.y(), s.normal_axis.z()};
          },
          [](SensorParameters& s, const std::vector<double>& v) {
            if (v.size() != 3) throw py::value_error("normal_axis needs three components");
            s.normal_axis = Eigen::Vector3d(v[0], v[1], v[2]);
          });

  py::class_<GraspParameters>(m, "GraspParameters")
      .def(py::init<>())
      .def_readwrite("base_link", &GraspParameters::base_link)
      .def_readwrite("joints", &GraspParameters::joints)
      .def_readwrite("sensors", &GraspParameters::sensors)
      .def_readwrite("tuning", &GraspParameters::tuning)
      .def_readwrite("contact_detection", &GraspParameters::contact_detection)
      .def_readwrite("noise_sigma", &GraspParameters::noise_sigma)
      .def_readwrite("contact_min_force", &GraspParameters::contact_min_force)
      .def_readwrite("false_alarms_per_hour", &GraspParameters::false_alarms_per_hour)
      .def_readwrite("sensor_rate", &GraspParameters::sensor_rate)
      .def_readwrite("reapproach_distance", &GraspParameters::reapproach_distance)
      .def_readwrite("rejoin_speed", &GraspParameters::rejoin_speed)
      .def_readwrite("release_threshold", &GraspParameters::release_threshold)
      .def_readwrite("contact_samples", &GraspParameters::contact_samples)
      .def_readwrite("release_samples", &GraspParameters::release_samples)
      .def_readwrite("sensor_timeout", &GraspParameters::sensor_timeout)
      .def_readwrite("max_stamp_skew", &GraspParameters::max_stamp_skew)
      .def_readwrite("max_sensor_latency", &GraspParameters::max_sensor_latency)
      .def_readwrite("delay_compensation", &GraspParameters::delay_compensation)
      .def_readwrite("settle_timeout", &GraspParameters::settle_timeout)
      .def_readwrite("goal_tolerance", &GraspParameters::goal_tolerance)
      .def_readwrite("settle_time", &GraspParameters::settle_time)
      .def_readwrite("settle_criterion", &GraspParameters::settle_criterion)
      .def_readwrite("stiffness_estimation", &GraspParameters::stiffness_estimation)
      .def_readwrite("stiffness_min", &GraspParameters::stiffness_min)
      .def_readwrite("stiffness_max", &GraspParameters::stiffness_max)
      .def_readwrite("stiffness_memory", &GraspParameters::stiffness_memory)
      .def_readwrite("stiffness_min_excitation", &GraspParameters::stiffness_min_excitation)
      .def_readwrite("proportional_cutoff", &GraspParameters::proportional_cutoff)
      .def_readwrite("drift_compensation", &GraspParameters::drift_compensation)
      .def_readwrite("drift_kp", &GraspParameters::drift_kp)
      .def_readwrite("drift_ki", &GraspParameters::drift_ki)
      .def_readwrite("drift_max_offset", &GraspParameters::drift_max_offset)
      .def_readwrite("drift_balance_rate", &GraspParameters::drift_balance_rate)
      .def_readwrite("drift_tolerance", &GraspParameters::drift_tolerance)
      .def_readwrite("jacobian_damping", &GraspParameters::jacobian_damping)
      .def_readwrite("max_delta_q", &GraspParameters::max_delta_q)
      .def_readwrite("backoff_speed", &GraspParameters::backoff_speed)
      .def_readwrite("overload_stiffness_ratio", &GraspParameters::overload_stiffness_ratio)
      .def_readwrite("closure_predicate", &GraspParameters::closure_predicate)
      .def_readwrite("closure_subsets", &GraspParameters::closure_subsets)
      .def_readwrite("friction_coefficient", &GraspParameters::friction_coefficient)
      .def_readwrite("torsion_coefficient", &GraspParameters::torsion_coefficient)
      .def_readwrite("friction_cone_edges", &GraspParameters::friction_cone_edges);

  py::class_<StiffnessEstimator>(m, "StiffnessEstimator",
                                 "The RLS estimate of k of stiffness_estimation.")
      .def(py::init([](const GraspParameters& p) {
             StiffnessEstimator estimator;
             estimator.configure(stiffnessEstimatorConfig(p));
             estimator.reset(p.tuning.stiffness);
             return estimator;
           }),
           py::arg("parameters"))
      .def("reset", &StiffnessEstimator::reset, py::arg("prior"))
      .def("restart", &StiffnessEstimator::restart)
      .def("update", &StiffnessEstimator::update, py::arg("squeeze"), py::arg("force"))
      .def_property_readonly("estimate", &StiffnessEstimator::estimate)
      .def_property_readonly("excitation", &StiffnessEstimator::excitation)
      .def_property_readonly("learning", &StiffnessEstimator::learning);

  py::class_<CusumDesign>(m, "CusumDesign")
      .def_readonly("drift", &CusumDesign::drift)
      .def_readonly("threshold", &CusumDesign::threshold)
      .def_readonly("false_alarm_arl", &CusumDesign::false_alarm_arl)
      .def_readonly("delay", &CusumDesign::delay);
  m.def("design_cusum", &designCusum, py::arg("sigma"), py::arg("min_force"), py::arg("rate"),
        py::arg("false_alarms_per_hour"),
        "The CUSUM of contact_detection: cusum for these parameters (cusum.h).");
  m.def("cusum_average_run_length", &cusumAverageRunLength, py::arg("mean"), py::arg("sigma"),
        py::arg("drift"), py::arg("threshold"), "Siegmund's approximation, in samples.");
  m.def(
      "count_contacts",
      [](const GraspParameters& p, const std::vector<double>& forces) {
        // The controller's own detector on a recording of one sensor, sampled at sensor_rate:
        // how often it declares contact (each onset once, as a grasp would see it).
        checkParameters(p);
        ContactDetector detector;
        detector.configure(contactDetectorConfig(p));
        std::size_t onsets = 0;
        for (std::size_t i = 0; i < forces.size(); ++i) {
          const double t = static_cast<double>(i) / p.sensor_rate;
          if (detector.update(t, TactileSample{forces[i], t}).contact) {
            ++onsets;
            detector.reset();  // noticed: the detector starts again, as a new grasp would
          }
        }
        return onsets;
      },
      py::arg("parameters"), py::arg("forces"),
      "Contacts the controller's detector declares on one sensor's samples (sensor_rate).");

  m.def("parameters_from_yaml", &parametersFromYaml, py::arg("yaml_text"));
  m.def("parameters_from_yaml_file", &parametersFromYamlFile, py::arg("path"));
  m.def(
      "validate",
      [](const GraspParameters& p) {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto& e : validate(p)) out.emplace_back(e.field, e.message);
        return out;
      },
      "Every error of a parameter set as (field, message) pairs.");

  py::class_<SensorStatus>(m, "SensorStatus")
      .def_readonly("phase", &SensorStatus::phase)
      .def_readonly("contact", &SensorStatus::contact)
      .def_readonly("stale", &SensorStatus::stale)
      .def_readonly("invalid", &SensorStatus::invalid)
      .def_readonly("rejected", &SensorStatus::rejected)
      .def_readonly("overload", &SensorStatus::overload)
      .def_readonly("force", &SensorStatus::force)
      .def_readonly("goal", &SensorStatus::goal)
      .def_readonly("error", &SensorStatus::error);
  py::class_<JointStatus>(m, "JointStatus")
      .def_readonly("phase", &JointStatus::phase)
      .def_readonly("frozen", &JointStatus::frozen)
      .def_readonly("command", &JointStatus::command)
      .def_readonly("delta", &JointStatus::delta);
  py::class_<ForceClosureResult>(m, "ForceClosureResult")
      .def_readonly("force_closure", &ForceClosureResult::force_closure)
      .def_readonly("surjective", &ForceClosureResult::surjective)
      .def_readonly("rank", &ForceClosureResult::rank)
      .def_readonly("margin", &ForceClosureResult::margin)
      .def_readonly("solved", &ForceClosureResult::solved)
      .def_readonly("iterations", &ForceClosureResult::iterations);
  py::class_<GraspStatus>(m, "GraspStatus")
      .def_readonly("sensors", &GraspStatus::sensors)
      .def_readonly("joints", &GraspStatus::joints)
      .def_readonly("closure", &GraspStatus::closure)
      .def_readonly("outcome", &GraspStatus::outcome)
      .def_readonly("unsettled_sensor", &GraspStatus::unsettled_sensor)
      .def_readonly("force_control_time", &GraspStatus::force_control_time)
      .def_readonly("stiffness", &GraspStatus::stiffness)
      .def_readonly("frame_error", &GraspStatus::frame_error)
      .def_readonly("events", &GraspStatus::events)
      .def_readonly("joint_state_invalid", &GraspStatus::joint_state_invalid)
      .def_readonly("time_invalid", &GraspStatus::time_invalid);

  py::class_<PyGraspController>(m, "GraspController")
      .def(py::init<const GraspParameters&, const std::string&>(), py::arg("parameters"),
           py::arg("urdf"))
      .def("start", &PyGraspController::start, py::arg("now"), py::arg("q_measured"),
           py::arg("q_command") = std::vector<double>{},
           "Begins a grasp; it continues from q_command, the command last sent (default: "
           "q_measured).")
      .def("update", &PyGraspController::update, py::arg("now"), py::arg("dt"),
           py::arg("q_measured"), py::arg("q_trajectory"), py::arg("samples"))
      .def(
          "set_tuning",
          [](PyGraspController& c, const ForceControlTuning& t) {
            const auto errors = validateTuningChange(c.controller().inForce(), t);
            if (!errors.empty()) throw InvalidParameters(errors);
            c.controller().setTuning(t);
          },
          py::arg("tuning"))
      .def(
          "set_goal_force",
          [](PyGraspController& c, long sensor, double goal) {
            const auto& sensors = c.controller().parameters().sensors;
            if (sensor < 0 || static_cast<std::size_t>(sensor) >= sensors.size()) {
              throw py::index_error("sensor " + std::to_string(sensor) + ": 0 to " +
                                    std::to_string(sensors.size() - 1));
            }
            const auto index = static_cast<std::size_t>(sensor);
            const auto errors = validateGoalChange(c.controller().inForce(), index, goal);
            if (!errors.empty()) throw InvalidParameters(errors);
            c.controller().setGoalForce(index, goal);
          },
          py::arg("sensor"), py::arg("goal"))
      .def_property_readonly("tuning", [](PyGraspController& c) { return c.controller().tuning(); })
      .def_property_readonly(
          "in_force", [](PyGraspController& c) { return c.controller().inForce(); },
          "The configured parameters with the tuning and goals set since (a copy): what a "
          "run-time change is validated against.")
      .def_property_readonly(
          "status", [](PyGraspController& c) { return c.controller().status(); },
          "A copy of the last cycle's status.");

  py::class_<FingerServoConfig>(m, "FingerServoConfig")
      .def(py::init<>())
      .def_readwrite("stiffness", &FingerServoConfig::stiffness)
      .def_readwrite("damping_ratio", &FingerServoConfig::damping_ratio)
      .def_readwrite("finger_mass", &FingerServoConfig::finger_mass)
      .def_readwrite("max_velocity", &FingerServoConfig::max_velocity)
      .def_readwrite("max_effort", &FingerServoConfig::max_effort)
      .def_readwrite("continuous_effort", &FingerServoConfig::continuous_effort)
      .def_readwrite("overload_time", &FingerServoConfig::overload_time)
      .def_readwrite("protection_time_constant", &FingerServoConfig::protection_time_constant)
      .def_readwrite("lower_limit", &FingerServoConfig::lower_limit)
      .def_readwrite("upper_limit", &FingerServoConfig::upper_limit);
  py::class_<LoadCellConfig>(m, "LoadCellConfig")
      .def(py::init<>())
      .def_readwrite("rate", &LoadCellConfig::rate)
      .def_readwrite("latency", &LoadCellConfig::latency)
      .def_readwrite("noise_std", &LoadCellConfig::noise_std)
      .def_readwrite("bias_error", &LoadCellConfig::bias_error)
      .def_readwrite("quantum", &LoadCellConfig::quantum);
  // The servo and the load cells are shared by both plants: the MuJoCo one drives them
  // from Python.
  py::class_<FingerServo>(m, "FingerServo")
      .def(py::init<const FingerServoConfig&>(), py::arg("config"))
      .def("effort", &FingerServo::effort, py::arg("h"), py::arg("command"), py::arg("q"),
           py::arg("v"))
      .def("limit_velocity", &FingerServo::limitVelocity, py::arg("v"))
      .def_property_readonly("last_effort", &FingerServo::lastEffort)
      .def_property_readonly("effort_limit", &FingerServo::effortLimit);
  py::enum_<LoadCellFault>(m, "LoadCellFault")
      .value("NONE", LoadCellFault::kNone)
      .value("STALE", LoadCellFault::kStale)
      .value("STUCK", LoadCellFault::kStuck)
      .value("NAN", LoadCellFault::kNan)
      .value("BIAS", LoadCellFault::kBias)
      .value("STAMP_INFINITE", LoadCellFault::kStampInfinite)
      .value("STAMP_FUTURE", LoadCellFault::kStampFuture)
      .value("STAMP_REPEATED", LoadCellFault::kStampRepeated)
      .value("STAMP_BACKWARDS", LoadCellFault::kStampBackwards);
  m.def("parse_load_cell_fault", &parseLoadCellFault, py::arg("name"));
  py::class_<LoadCells>(m, "LoadCells")
      .def(py::init<const LoadCellConfig&, std::uint32_t>(), py::arg("config"), py::arg("seed"))
      .def(
          "update",
          [](LoadCells& cells, double time, double slack, double left, double right) {
            cells.update(time, slack, {left, right});
          },
          py::arg("time"), py::arg("slack"), py::arg("left"), py::arg("right"))
      .def("sample", &LoadCells::sample, py::arg("sensor"))
      .def("set_fault", &LoadCells::setFault, py::arg("sensor"), py::arg("fault"),
           py::arg("value") = 0.0)
      .def("fault", &LoadCells::fault, py::arg("sensor"))
      .def_property_readonly("capacity", &LoadCells::capacity)
      .def_static("check_fault", &LoadCells::checkFault, py::arg("fault"), py::arg("value"));
  py::class_<ObjectConfig>(m, "ObjectConfig")
      .def(py::init<>())
      .def_readwrite("mass", &ObjectConfig::mass)
      .def_readwrite("diameter", &ObjectConfig::diameter)
      .def_readwrite("stiffness", &ObjectConfig::stiffness)
      .def_readwrite("damping", &ObjectConfig::damping)
      .def_readwrite("elastic_limit", &ObjectConfig::elastic_limit)
      .def_readwrite("hardening", &ObjectConfig::hardening)
      .def_readwrite("static_friction", &ObjectConfig::static_friction)
      .def_readwrite("kinetic_friction", &ObjectConfig::kinetic_friction)
      .def_readwrite("offset", &ObjectConfig::offset);
  py::class_<PlantConfig>(m, "PlantConfig")
      .def(py::init<>())
      .def_readwrite("servo", &PlantConfig::servo)
      .def_readwrite("load_cell", &PlantConfig::load_cell)
      .def_readwrite("object", &PlantConfig::object)
      .def_readwrite("with_object", &PlantConfig::with_object)
      .def_readwrite("finger_offset", &PlantConfig::finger_offset)
      .def_readwrite("physics_dt", &PlantConfig::physics_dt)
      .def_readwrite("gravity", &PlantConfig::gravity)
      .def_readwrite("seed", &PlantConfig::seed);

  m.def("validate_plant_config", &validatePlantConfig, py::arg("config"), py::arg("q0_left"),
        py::arg("q0_right"), "Raises InvalidPlantConfig naming the field.");
  py::class_<GripperPlant>(m, "GripperPlant")
      .def(py::init<const PlantConfig&, double, double>(), py::arg("config"), py::arg("q0_left"),
           py::arg("q0_right"))
      .def_readonly_static("MAX_STEP", &GripperPlant::kMaxStep)
      .def("step", &GripperPlant::step, py::arg("dt"), py::arg("command_left"),
           py::arg("command_right"))
      .def("set_external_force", &GripperPlant::setExternalForce, py::arg("force"))
      .def_property_readonly("time", &GripperPlant::time)
      .def("position", &GripperPlant::position, py::arg("finger"))
      .def("velocity", &GripperPlant::velocity, py::arg("finger"))
      .def("effort", &GripperPlant::effort, py::arg("finger"))
      .def("effort_limit", &GripperPlant::effortLimit, py::arg("finger"))
      .def("contact_force", &GripperPlant::contactForce, py::arg("finger"))
      .def("sample", &GripperPlant::sample, py::arg("finger"))
      .def("set_sensor_fault", &GripperPlant::setSensorFault, py::arg("finger"), py::arg("fault"),
           py::arg("value") = 0.0)
      .def_property_readonly("object_position", &GripperPlant::objectPosition)
      .def_property_readonly("object_displacement", &GripperPlant::objectDisplacement)
      .def_property_readonly("plastic_deformation", &GripperPlant::plasticDeformation)
      .def_property_readonly("rest_diameter", &GripperPlant::restDiameter)
      .def_property_readonly("gap", &GripperPlant::gap);
}
