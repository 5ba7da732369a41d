"""Property-based tests (hypothesis) of the YAML loader and of the core through its bindings:
arbitrary values and call sequences end in a result or in an exception whose message names
the field, never a crash, a hang, a non-finite command or a setter that accepts what the YAML
refuses. Derandomised, so that CI runs the same examples every time."""

import math

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tactile_grasp_controller import _core, resources

SETTINGS = settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    database=None,  # nothing written into the repository
    suppress_health_check=[HealthCheck.too_slow],
)
BASE = yaml.safe_load(resources.gripper_config().read_text())
URDF = resources.gripper_urdf().read_text()
SCALAR_KEYS = sorted(k for k, v in BASE.items() if not isinstance(v, list | dict))

values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.booleans(),
    st.none(),
    st.text(max_size=12),
    st.lists(st.floats(allow_nan=False, width=32), max_size=3),
)


def with_overrides(overrides: dict) -> str:
    document = dict(BASE)
    document.update(overrides)
    return yaml.safe_dump(document)


@SETTINGS
@given(st.dictionaries(st.sampled_from(SCALAR_KEYS), values, min_size=1, max_size=3))
def test_the_yaml_loader_names_the_field_of_every_rejection(overrides):
    try:
        parameters = _core.parameters_from_yaml(with_overrides(overrides))
    except ValueError as error:  # InvalidParameters: "field: message; ..."
        named = [key for key in overrides if key in str(error)]
        # Every other field is as the shipped file has it: the error is about a given one, or
        # about a field whose rule depends on one (e.g. release_threshold < noise_threshold).
        assert named or any(k in str(error) for k in ("sensors[", "release_threshold")), error
    else:
        assert _core.validate(parameters) == []


@SETTINGS
@given(
    st.sampled_from(["sensors", "joints", "base_link"]),
    st.one_of(values, st.lists(values, max_size=3), st.dictionaries(st.text(max_size=8), values)),
)
def test_a_malformed_structure_is_refused_by_name(key, value):
    try:
        _core.parameters_from_yaml(with_overrides({key: value}))
    except (ValueError, RuntimeError) as error:
        assert key in str(error) or "sensors[" in str(error), error


finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)
anything = st.floats(allow_nan=True, allow_infinity=True)

update = st.tuples(
    st.just("update"),
    st.one_of(st.floats(min_value=0.0, max_value=0.05), anything),  # time step to now
    st.one_of(st.floats(min_value=1e-4, max_value=0.02), anything),  # dt
    st.lists(
        st.one_of(st.floats(min_value=0.0, max_value=0.045), anything), min_size=2, max_size=2
    ),  # q
    st.lists(st.floats(min_value=-0.01, max_value=0.05), min_size=2, max_size=2),  # trajectory
    st.lists(
        st.tuples(
            st.one_of(st.floats(min_value=-1.0, max_value=10.0), anything),
            st.one_of(st.floats(min_value=-0.5, max_value=0.05), anything),
        ),
        min_size=2,
        max_size=2,
    ),  # (force, stamp offset from now)
)
tuning = st.tuples(
    st.just("tuning"),
    st.sampled_from(["kp", "ki", "stiffness", "noise_threshold"]),
    st.one_of(finite, anything),
)
start = st.tuples(
    st.just("start"),
    st.lists(
        st.one_of(st.floats(min_value=0.0, max_value=0.045), anything), min_size=2, max_size=2
    ),
    st.lists(st.one_of(st.floats(min_value=-1.0, max_value=1.0), anything), min_size=2, max_size=2),
)
goal = st.tuples(
    st.just("goal"), st.integers(min_value=-1, max_value=3), st.one_of(finite, anything)
)


def valid_clock(now, dt):
    return math.isfinite(now) and math.isfinite(dt) and dt > 0


@SETTINGS
@given(st.lists(st.one_of(update, tuning, goal, start), min_size=1, max_size=60))
def test_any_call_sequence_gives_finite_commands_or_a_named_error(calls):
    parameters = _core.parameters_from_yaml_file(str(resources.gripper_config()))
    controller = _core.GraspController(parameters, URDF)
    controller.start(0.0, [0.04, 0.04])
    now = 0.0
    goals = [s.goal_force for s in parameters.sensors]  # what is in force
    for call in calls:
        if call[0] == "update":
            _, step, dt, q, trajectory, samples = call
            candidate = now + step
            tactile = [_core.TactileSample(f, candidate + s) for f, s in samples]
            if not valid_clock(candidate, dt):
                try:
                    controller.update(candidate, dt, q, trajectory, tactile)
                except ValueError as error:
                    assert "now" in str(error) or "dt" in str(error)
                else:
                    raise AssertionError(f"accepted now={candidate}, dt={dt}")
                continue
            now = candidate
            command = controller.update(now, dt, q, trajectory, tactile)
            assert all(math.isfinite(c) for c in command), (command, call)
        elif call[0] == "start":
            _, q, command = call
            known = all(
                math.isfinite(a) or math.isfinite(b) for a, b in zip(q, command, strict=True)
            )
            try:
                controller.start(now, q, command)
            except ValueError as error:
                assert not known and "start" in str(error)
            else:
                assert known
        elif call[0] == "tuning":
            _, name, value = call
            before = controller.tuning
            changed = controller.tuning
            setattr(changed, name, value)
            expected = _core.parameters_from_yaml_file(str(resources.gripper_config()))
            sensors = expected.sensors
            for s, g in zip(sensors, goals, strict=True):
                s.goal_force = g
            expected.sensors = sensors
            expected.tuning = changed
            refused = _core.validate(expected)
            try:
                controller.set_tuning(changed)
            except ValueError as error:
                assert refused, f"refused what the YAML accepts: {error}"
                assert name in str(error) or "sensors[" in str(error) or "release" in str(error)
                assert getattr(controller.tuning, name) == getattr(before, name) or (
                    math.isnan(getattr(before, name))
                )
            else:
                assert not refused, f"accepted {name}={value}, the YAML refuses: {refused}"
        else:
            _, sensor, value = call
            try:
                controller.set_goal_force(sensor, value)
            except IndexError as error:
                assert sensor not in (0, 1), error
                assert "sensor" in str(error)
            except ValueError as error:
                assert "goal_force" in str(error)
            else:
                assert sensor in (0, 1) and math.isfinite(value)
                assert controller.tuning.noise_threshold < value <= 8.0
                goals[sensor] = value
