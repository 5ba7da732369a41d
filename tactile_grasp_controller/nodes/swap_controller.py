#!/usr/bin/env python3
"""Replace a running controller by another of the same name, e.g. TIAGo's stock
gripper_controller by the tactile one, so that every client of
/gripper_controller/follow_joint_trajectory keeps working, without ever leaving the robot
without that controller.

The replacement's parameters must already be under /<name> (the launch file loads them): the
running controller read its own when it was loaded, so overwriting them does not disturb it.
The swap then
1. loads the replacement under a probe name first (its parameter tree copied from /<name> to
   /<name>_swap_probe): if that fails, the running controller is left untouched and running;
2. unloads the probe (and deletes its parameters);
3. stops and unloads the running controller, loads the replacement under <name> and starts it;
4. on any failure in step 3, restores the previous controller: /<name>/type is set back to its
   type, and it is loaded and, if it was running, started again.
The exit status is 0 when the replacement runs, 1 otherwise (the message says what failed and
what runs now). With --stay (the launch's default) the node then waits and, on shutdown, stops
and unloads the replacement and restores the previous controller in the same way.

The probe is loaded with the same parameters, robot_description and hardware as the real
load, so it fails for the same reasons (an unknown type, a missing joint or sensor frame, a
rejected parameter); parameters that a controller resolves relative to its own namespace
resolve under the probe's while it exists.

Usage: swap_controller.py [--stay] [--cm /controller_manager] [--timeout 30] NAME
"""

import argparse
import contextlib
import sys
import time

PROBE_SUFFIX = "_swap_probe"


class SwapError(RuntimeError):
    """A step of the swap failed; the message says what and what runs now."""


def controller_state(cm, name):
    """(state, type) of the controller, state 'running', 'stopped', 'initialized', ...;
    (None, None) when it is not loaded."""
    for loaded, state, kind in cm.list():
        if loaded == name:
            return state, kind
    return None, None


def _unload(cm, name):
    """Stops `name` if it runs and unloads it if it is loaded. Returns what failed, or None."""
    state, kind = controller_state(cm, name)
    if state == "running" and not cm.stop(name):
        return f"could not stop {name} ({kind})"
    if state is not None and not cm.unload(name):
        return f"could not unload {name} ({kind})"
    return None


def probe(cm, params, name, probe_name=None):
    """Steps 1-2: loads the parameters of /<name> as controller <name>_swap_probe and unloads it
    again, leaving <name> alone. Returns the replacement's type; raises SwapError when it does
    not load."""
    probe_name = probe_name or name + PROBE_SUFFIX
    tree = params.get(f"/{name}")
    if not isinstance(tree, dict) or "type" not in tree:
        raise SwapError(f"/{name}/type is not set: there is no replacement to load")
    kind = tree["type"]
    leftover = _unload(cm, probe_name)  # a probe left by a swap that was killed
    if leftover:
        raise SwapError(f"{leftover} (left by an earlier swap); {name} was not touched")
    if params.has(f"/{probe_name}"):
        params.delete(f"/{probe_name}")
    params.set(f"/{probe_name}", tree)
    try:
        if not cm.load(probe_name):
            raise SwapError(
                f"the replacement {kind} does not load (tried as {probe_name}; see "
                f"controller_manager's log for why); {name} was not touched"
            )
        if not cm.unload(probe_name):
            raise SwapError(f"could not unload the probe {probe_name}; {name} was not touched")
    finally:
        params.delete(f"/{probe_name}")
    return kind


class _Progress:
    """What step 3 has done so far, for restore()."""

    def __init__(self):
        self.stock_unloaded = False


def replace(cm, name, progress):
    """Step 3: stops and unloads `name` if loaded, loads it from its current parameters and
    starts it. Raises SwapError with what failed."""
    failure = _unload(cm, name)
    if failure:
        raise SwapError(failure)
    progress.stock_unloaded = True
    if not cm.load(name):
        raise SwapError(f"could not load {name} after the probe did: see controller_manager's log")
    if not cm.start(name):
        raise SwapError(f"could not start {name}: see controller_manager's log")
    state, kind = controller_state(cm, name)
    if state != "running":
        raise SwapError(f"{name} ({kind}) is {state} after it was started")


def restore(cm, params, name, state, kind, progress):
    """Step 4: brings back the controller that was loaded as `name` (of type `kind`, in
    `state`) before replace() began. Raises SwapError when it cannot."""
    params.set(f"/{name}/type", kind)
    now, _ = controller_state(cm, name)
    if progress.stock_unloaded or now is None:
        if now is not None:  # the replacement, loaded and perhaps running
            failure = _unload(cm, name)
            if failure:
                raise SwapError(failure)
        if not cm.load(name):
            raise SwapError(f"could not load {name} as {kind} again")
        now, _ = controller_state(cm, name)
    if state == "running" and now != "running" and not cm.start(name):
        raise SwapError(f"could not start {name} ({kind}) again")


def swap(cm, params, name):
    """Replaces the controller `name` by the one its parameters now describe (steps 1-4).

    Returns the running controller's type. Raises SwapError saying what failed and what runs
    now; the previous controller then runs (or is loaded, if it was not running), unless the
    message says that restoring it failed too.
    """
    state, kind = controller_state(cm, name)
    replacement = probe(cm, params, name)
    progress = _Progress()
    try:
        replace(cm, name, progress)
    except Exception as error:  # any failure, service errors included
        if state is None:
            with contextlib.suppress(Exception):  # the message is about `error`
                _unload(cm, name)  # what did load of the replacement
            raise SwapError(f"{error}; nothing was loaded as {name} before") from error
        try:
            restore(cm, params, name, state, kind, progress)
        except Exception as restore_error:
            raise SwapError(
                f"{error}; restoring the previous {name} ({kind}) failed too: {restore_error}"
            ) from error
        raise SwapError(
            f"{error}; restored the previous {name}, a {state} {kind} (/{name}/type set back)"
        ) from error
    return controller_state(cm, name)[1] or replacement


def unswap(cm, params, name, state, kind):
    """On shutdown: stops and unloads the replacement and restores the previous controller."""
    if state is None:
        failure = _unload(cm, name)
        if failure:
            raise SwapError(failure)
        return
    progress = _Progress()
    progress.stock_unloaded = True
    restore(cm, params, name, state, kind, progress)


class RosControllerManager:
    """controller_manager's services; every call answers True when it succeeded."""

    def __init__(self, cm, timeout):
        import rospy
        from controller_manager_msgs.srv import (
            ListControllers,
            LoadController,
            SwitchController,
            SwitchControllerRequest,
            UnloadController,
        )

        kinds = {
            "list_controllers": ListControllers,
            "load_controller": LoadController,
            "unload_controller": UnloadController,
            "switch_controller": SwitchController,
        }
        self._proxies = {}
        for service, kind in kinds.items():
            rospy.wait_for_service(f"{cm}/{service}", timeout)
            self._proxies[service] = rospy.ServiceProxy(f"{cm}/{service}", kind)
        self._strict = SwitchControllerRequest.STRICT

    def list(self, attempts=3):
        """The controllers. A read, so it is tried again: rospy's "returned no response" (the
        connection closed before an answer) came once in a full test run."""
        import rospy

        for attempt in range(attempts):
            try:
                answer = self._proxies["list_controllers"]()
                return [(c.name, c.state, c.type) for c in answer.controller]
            except rospy.ServiceException:
                if attempt == attempts - 1:
                    raise
                time.sleep(0.2)  # rospy.sleep refuses during shutdown, where restore lists too
        return []

    def load(self, name):
        return self._proxies["load_controller"](name).ok

    def unload(self, name):
        return self._proxies["unload_controller"](name).ok

    def start(self, name):
        return self._proxies["switch_controller"]([name], [], self._strict, False, 0.0).ok

    def stop(self, name):
        return self._proxies["switch_controller"]([], [name], self._strict, False, 0.0).ok


class RosParameters:
    """The parameter server."""

    def __init__(self):
        import rospy

        self._rospy = rospy

    def get(self, key, default=None):
        return self._rospy.get_param(key, default)

    def set(self, key, value):
        self._rospy.set_param(key, value)

    def has(self, key):
        return self._rospy.has_param(key)

    def delete(self, key):
        if self._rospy.has_param(key):
            self._rospy.delete_param(key)


def main(argv):
    import rospy

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("name")
    parser.add_argument("--cm", default="/controller_manager")
    parser.add_argument("--timeout", type=float, default=30.0, help="s to wait for the services")
    parser.add_argument(
        "--stay", action="store_true", help="restore the previous controller on shutdown"
    )
    args = parser.parse_args(rospy.myargv(argv)[1:])
    rospy.init_node("swap_controller", anonymous=True)
    try:
        cm = RosControllerManager(args.cm, args.timeout)
        params = RosParameters()
        state, kind = controller_state(cm, args.name)
        new_kind = swap(cm, params, args.name)
    except (rospy.ROSException, rospy.ServiceException, SwapError) as error:
        rospy.logfatal(f"swap_controller: {error}")
        return 1
    rospy.loginfo(f"swap_controller: {args.name} is now a running {new_kind}")
    if args.stay:
        # A client shutdown hook runs before rospy refuses service calls.
        def restore_on_shutdown():
            try:
                unswap(cm, params, args.name, state, kind)
            except (rospy.ROSException, rospy.ServiceException, SwapError) as error:
                rospy.logerr(f"swap_controller: on shutdown: {error}")
                return
            if state is not None:
                rospy.loginfo(f"swap_controller: {args.name} is a {state} {kind} again")

        rospy.on_shutdown(restore_on_shutdown)
        rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
