"""The pybind11 bindings drive the C++ core and report its errors as Python exceptions."""

import pytest

from tactile_grasp_controller import _core, resources


def gripper():
    parameters = _core.parameters_from_yaml_file(str(resources.gripper_config()))
    return parameters, resources.gripper_urdf().read_text()


def test_parameters_load_with_the_papers_values_and_what_goes_beyond_them():
    parameters, _ = gripper()
    assert parameters.tuning.kp == pytest.approx(1.9)
    assert parameters.tuning.ki == pytest.approx(6.2)  # with delay_compensation (paper: 3.2)
    assert parameters.delay_compensation
    assert parameters.settle_criterion == _core.SettleCriterion.WINDOW
    assert parameters.contact_detection == _core.ContactDetection.CUSUM
    assert parameters.max_sensor_latency == pytest.approx(0.2)
    assert parameters.tuning.noise_threshold == pytest.approx(0.21)
    assert [s.name for s in parameters.sensors] == ["left", "right"]
    assert _core.validate(parameters) == []


def test_invalid_parameters_name_the_field():
    parameters, urdf = gripper()
    tuning = parameters.tuning
    tuning.ki = -1.0
    parameters.tuning = tuning
    assert _core.validate(parameters)[0][0] == "ki"
    with pytest.raises(ValueError, match="ki: -1 is out of range"):
        _core.GraspController(parameters, urdf)
    with pytest.raises(ValueError, match="not a known grasp parameter"):
        _core.parameters_from_yaml("kp_gain: 3\n")
    with pytest.raises(RuntimeError, match="not valid YAML"):
        _core.parameters_from_yaml("kp: [1, 2")


def test_wrong_urdf_frame_is_a_kinematics_error():
    parameters, urdf = gripper()
    sensors = parameters.sensors
    sensors[0].frame = "gripper_left_fingertip"
    parameters.sensors = sensors
    with pytest.raises(_core.KinematicsError, match="'gripper_left_fingertip' is not a link"):
        _core.GraspController(parameters, urdf)


def test_sensors_given_by_parent_link_and_origin():
    parameters, urdf = gripper()
    bare = resources.project_root() / "test" / "urdf" / "tiago_gripper_without_sensor_links.urdf"
    sensors = parameters.sensors
    for sensor, side, y in zip(sensors, ("left", "right"), (0.005, -0.005), strict=True):
        sensor.frame = ""
        sensor.parent = f"gripper_{side}_finger_link"
        sensor.origin = _core.FixedOrigin([0.08, y, 0.0])
    assert sensors[0].origin.xyz == [0.08, 0.005, 0.0]
    assert sensors[0].origin.rpy == [0.0, 0.0, 0.0]
    parameters.sensors = sensors
    assert _core.validate(parameters) == []
    by_parent = _core.GraspController(parameters, bare.read_text())
    by_frame = _core.GraspController(gripper()[0], urdf)
    for controller in (by_parent, by_frame):
        controller.start(0.0, [0.03, 0.03])
    touching = [_core.TactileSample(0.5, 0.01), _core.TactileSample(0.0, 0.01)]
    assert by_parent.update(0.011, 0.001, [0.03, 0.03], [0.0, 0.0], touching) == by_frame.update(
        0.011, 0.001, [0.03, 0.03], [0.0, 0.0], touching
    )
    sensors[0].origin = None
    parameters.sensors = sensors
    assert _core.validate(parameters)[0][0] == "sensors[left].origin"
    with pytest.raises(ValueError, match="xyz needs three components"):
        _core.FixedOrigin([0.08, 0.0])


def test_controller_update_follows_the_trajectory_without_contact():
    parameters, urdf = gripper()
    controller = _core.GraspController(parameters, urdf)
    controller.start(0.0, [0.04, 0.04])
    samples = [_core.TactileSample(0.0, 0.0), _core.TactileSample(0.0, 0.0)]
    command = controller.update(0.001, 0.001, [0.04, 0.04], [0.039, 0.038], samples)
    assert command == [0.039, 0.038]
    assert controller.status.joints[0].phase == _core.Phase.TRAJECTORY


def test_controller_rejects_wrong_sizes_and_goals():
    parameters, urdf = gripper()
    controller = _core.GraspController(parameters, urdf)
    with pytest.raises(ValueError, match="one value per controlled joint"):
        controller.update(0.0, 0.001, [0.04], [0.04, 0.04], [])
    with pytest.raises(ValueError, match=r"goal_force: 50 is out of range: must be in \(0, 8\]"):
        controller.set_goal_force(0, 50.0)
    with pytest.raises(IndexError):
        controller.set_goal_force(5, 1.0)
    bad = _core.ForceControlTuning()
    bad.stiffness = 0.0
    with pytest.raises(ValueError, match="stiffness"):
        controller.set_tuning(bad)


def test_contact_stops_the_finger_through_the_bindings():
    parameters, urdf = gripper()
    controller = _core.GraspController(parameters, urdf)
    controller.start(0.0, [0.03, 0.03])
    touching = [_core.TactileSample(0.5, 0.01), _core.TactileSample(0.0, 0.01)]
    command = controller.update(0.011, 0.001, [0.03, 0.03], [0.0, 0.0], touching)
    assert command == [0.03, 0.0]  # the left finger holds, the right one follows
    assert controller.status.joints[0].phase == _core.Phase.CONTACT
    assert controller.status.events & _core.EVENT_CONTACT


def test_plant_errors_name_the_field():
    config = _core.PlantConfig()
    obj = config.object
    obj.mass = -1.0
    config.object = obj
    with pytest.raises(_core.InvalidPlantConfig, match=r"object\.mass = -1"):
        _core.GripperPlant(config, 0.04, 0.04)
