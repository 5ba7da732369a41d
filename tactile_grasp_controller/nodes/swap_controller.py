#!/usr/bin/env python3
"""Replace a running controller by another of the same name, e.g. TIAGo's stock
gripper_controller by the tactile one, so that every client of
/gripper_controller/follow_joint_trajectory keeps working.

The replacement's parameters must already be under /<name> (the launch file loads them): the
running controller read its own when it was loaded, so overwriting them does not disturb it.
The swap stops and unloads the running controller, loads the one the parameters now describe
and starts it. With --stay (the launch's default) the node then waits and, on shutdown, stops
and unloads it as controller_manager's spawner does; the stock controller comes back with the
robot's own bringup, since its parameters were replaced.

Usage: swap_controller.py [--stay] [--cm /controller_manager] [--timeout 30] NAME
"""

import argparse
import sys

import rospy
from controller_manager_msgs.srv import (
    ListControllers,
    LoadController,
    SwitchController,
    SwitchControllerRequest,
    UnloadController,
)


def controller_state(services, name):
    """(state, type) of the controller, state 'running', 'stopped', ...; (None, None) when it
    is not loaded."""
    for controller in services["list"]().controller:
        if controller.name == name:
            return controller.state, controller.type
    return None, None


def swap(services, name):
    """Stops and unloads `name` if loaded, loads it from its current parameters and starts it.

    Returns the loaded controller's type. Raises RuntimeError with what failed.
    """
    state, old_type = controller_state(services, name)
    stop = SwitchControllerRequest.STRICT
    if state == "running" and not services["switch"]([], [name], stop, False, 0.0).ok:
        raise RuntimeError(f"could not stop {name} ({old_type})")
    if state is not None and not services["unload"](name).ok:
        raise RuntimeError(f"could not unload {name} ({old_type})")
    if not services["load"](name).ok:
        kind = rospy.get_param(f"/{name}/type", "<no type parameter>")
        raise RuntimeError(
            f"could not load {name} as {kind}: see controller_manager's log; "
            f"{'the old controller is unloaded' if state else 'nothing was loaded before'}"
        )
    if not services["switch"]([name], [], SwitchControllerRequest.STRICT, False, 0.0).ok:
        raise RuntimeError(f"could not start {name}")
    return controller_state(services, name)[1]


def connect(cm, timeout):
    kinds = {
        "list": ("list_controllers", ListControllers),
        "load": ("load_controller", LoadController),
        "unload": ("unload_controller", UnloadController),
        "switch": ("switch_controller", SwitchController),
    }
    services = {}
    for key, (service, kind) in kinds.items():
        rospy.wait_for_service(f"{cm}/{service}", timeout)
        services[key] = rospy.ServiceProxy(f"{cm}/{service}", kind)
    return services


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("name")
    parser.add_argument("--cm", default="/controller_manager")
    parser.add_argument("--timeout", type=float, default=30.0, help="s to wait for the services")
    parser.add_argument("--stay", action="store_true", help="unload the controller on shutdown")
    args = parser.parse_args(rospy.myargv(argv)[1:])
    rospy.init_node("swap_controller", anonymous=True)
    try:
        services = connect(args.cm, args.timeout)
        kind = swap(services, args.name)
    except (rospy.ROSException, rospy.ServiceException, RuntimeError) as error:
        rospy.logfatal(f"swap_controller: {error}")
        return 1
    rospy.loginfo(f"swap_controller: {args.name} is now a running {kind}")
    if args.stay:
        rospy.spin()
        try:
            services["switch"]([], [args.name], SwitchControllerRequest.STRICT, False, 0.0)
            services["unload"](args.name)
        except rospy.ServiceException:
            pass  # controller_manager went first
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
