"""swap_controller.py's steps against a fake controller_manager: the replacement is probed
under another name first, and every failure after the stock controller was touched brings the
stock controller back."""

import importlib.util
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "tactile_grasp_controller" / "nodes"
SPEC = importlib.util.spec_from_file_location("swap_controller", SCRIPT / "swap_controller.py")
swap_controller = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(swap_controller)

STOCK = "position_controllers/JointTrajectoryController"
TACTILE = "tactile_grasp_controller/TactileGraspController"
NAME = "gripper_controller"
PROBE = NAME + swap_controller.PROBE_SUFFIX


class ServiceError(Exception):
    """Stands for rospy.ServiceException."""


class FakeParameters:
    def __init__(self, tree):
        self.tree = tree  # {"/name": {...}}

    def get(self, key, default=None):
        return self.tree.get(key.rstrip("/"), default)

    def set(self, key, value):
        namespace, _, leaf = key.rpartition("/")
        if namespace and namespace in self.tree:
            self.tree[namespace][leaf] = value
        else:
            self.tree[key] = dict(value) if isinstance(value, dict) else value

    def has(self, key):
        return key in self.tree

    def delete(self, key):
        self.tree.pop(key, None)


class FakeControllerManager:
    """Loads a controller when its type is known and its parameters are good; `fail` makes
    a call (("load", name), ("start", name), ...) answer False, `broken` makes it raise, each
    for the given number of calls."""

    def __init__(self, params, loaded=None):
        self.params = params
        self.loaded = dict(loaded or {})  # name -> [state, type]
        self.calls = []
        self.fail = {}
        self.broken = {}

    def _call(self, op, name):
        self.calls.append((op, name))
        key = (op, name)
        if self.broken.get(key, 0) > 0:
            self.broken[key] -= 1
            raise ServiceError(f"{op} {name}: connection lost")
        if self.fail.get(key, 0) > 0:
            self.fail[key] -= 1
            return False
        return True

    def list(self):
        return [(name, state, kind) for name, (state, kind) in self.loaded.items()]

    def load(self, name):
        if not self._call("load", name) or name in self.loaded:
            return False
        tree = self.params.get(f"/{name}") or {}
        kind = tree.get("type")
        if kind not in (STOCK, TACTILE) or tree.get("grasp", {}).get("frame") == "no_such_link":
            return False
        self.loaded[name] = ["initialized", kind]
        return True

    def unload(self, name):
        if not self._call("unload", name) or self.loaded.get(name, ["running"])[0] == "running":
            return False
        del self.loaded[name]
        return True

    def start(self, name):
        if not self._call("start", name) or name not in self.loaded:
            return False
        self.loaded[name][0] = "running"
        return True

    def stop(self, name):
        if not self._call("stop", name) or name not in self.loaded:
            return False
        self.loaded[name][0] = "stopped"
        return True


def robot(replacement=TACTILE, stock_state="running", frame="gripper_left_fingertip_link"):
    """The stock controller loaded in `stock_state`, the replacement's parameters over its own."""
    params = FakeParameters({f"/{NAME}": {"type": replacement, "grasp": {"frame": frame}}})
    loaded = {NAME: [stock_state, STOCK]} if stock_state else {}
    return FakeControllerManager(params, loaded), params


def test_the_replacement_is_probed_then_swapped_in_under_the_same_name():
    cm, params = robot()
    assert swap_controller.swap(cm, params, NAME) == TACTILE
    assert cm.loaded == {NAME: ["running", TACTILE]}
    assert cm.calls == [
        ("load", PROBE),
        ("unload", PROBE),
        ("stop", NAME),
        ("unload", NAME),
        ("load", NAME),
        ("start", NAME),
    ]
    assert not params.has(f"/{PROBE}")


@pytest.mark.parametrize(
    ("replacement", "frame"),
    [
        ("no_such_package/NoSuchController", "gripper_left_fingertip_link"),
        (TACTILE, "no_such_link"),
    ],
)
def test_a_replacement_that_does_not_load_leaves_the_stock_controller_running(replacement, frame):
    cm, params = robot(replacement, frame=frame)
    with pytest.raises(swap_controller.SwapError, match=r"does not load.*was not touched"):
        swap_controller.swap(cm, params, NAME)
    assert cm.loaded == {NAME: ["running", STOCK]}
    assert cm.calls == [("load", PROBE)]
    assert not params.has(f"/{PROBE}")


@pytest.mark.parametrize(
    ("op", "how"),
    [
        ("stop", "fail"),
        ("unload", "fail"),
        ("load", "fail"),
        ("start", "fail"),
        ("unload", "broken"),
        ("load", "broken"),
        ("start", "broken"),
    ],
)
def test_any_failure_after_the_probe_restores_the_stock_controller(op, how):
    cm, params = robot()
    getattr(cm, how)[(op, NAME)] = 1
    with pytest.raises(swap_controller.SwapError, match="restored the previous gripper_controller"):
        swap_controller.swap(cm, params, NAME)
    assert cm.loaded == {NAME: ["running", STOCK]}
    assert params.get(f"/{NAME}")["type"] == STOCK


def test_a_replacement_that_stops_at_once_is_swapped_out_again():
    cm, params = robot()
    start = cm.start

    def start_and_abort(name):
        started = start(name)
        if cm.loaded[name][1] == TACTILE:
            cm.loaded[name][0] = "aborted"
        return started

    cm.start = start_and_abort
    with pytest.raises(swap_controller.SwapError, match="is aborted after it was started"):
        swap_controller.swap(cm, params, NAME)
    assert cm.loaded == {NAME: ["running", STOCK]}


def test_a_failed_restore_says_so():
    cm, params = robot()
    cm.fail[("start", NAME)] = 2  # the replacement, then the stock controller
    with pytest.raises(swap_controller.SwapError, match=r"restoring the previous .* failed too"):
        swap_controller.swap(cm, params, NAME)


def test_a_stopped_stock_controller_comes_back_stopped():
    cm, params = robot(stock_state="stopped")
    cm.fail[("load", NAME)] = 1
    with pytest.raises(swap_controller.SwapError, match="restored"):
        swap_controller.swap(cm, params, NAME)
    assert cm.loaded == {NAME: ["initialized", STOCK]}
    assert ("stop", NAME) not in cm.calls


def test_nothing_loaded_before_is_nothing_to_restore():
    cm, params = robot(stock_state=None)
    assert swap_controller.swap(cm, params, NAME) == TACTILE
    cm, params = robot(stock_state=None)
    cm.fail[("start", NAME)] = 1
    with pytest.raises(swap_controller.SwapError, match="nothing was loaded as gripper_controller"):
        swap_controller.swap(cm, params, NAME)
    assert cm.loaded == {}


def test_a_probe_left_by_an_earlier_swap_is_unloaded_first():
    cm, params = robot()
    cm.loaded[PROBE] = ["initialized", TACTILE]
    assert swap_controller.swap(cm, params, NAME) == TACTILE
    assert PROBE not in cm.loaded


def test_without_a_type_there_is_nothing_to_swap_in():
    cm, params = robot()
    params.tree[f"/{NAME}"].pop("type")
    with pytest.raises(swap_controller.SwapError, match="type is not set"):
        swap_controller.swap(cm, params, NAME)
    assert cm.calls == []


def test_unswap_brings_the_stock_controller_back():
    cm, params = robot()
    swap_controller.swap(cm, params, NAME)
    swap_controller.unswap(cm, params, NAME, "running", STOCK)
    assert cm.loaded == {NAME: ["running", STOCK]}
    assert params.get(f"/{NAME}")["type"] == STOCK
