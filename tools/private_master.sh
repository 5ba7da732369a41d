# Sourced by the benchmark scripts: the build's ROS environment and a private ROS master on
# port $1, stopped when the sourcing script exits.
source build/devel/setup.bash
export ROS_MASTER_URI="http://127.0.0.1:$1"
rosmaster --core -p "$1" >/dev/null 2>&1 &
_private_master=$!
trap 'kill $_private_master 2>/dev/null || true' EXIT
until rosparam list >/dev/null 2>&1; do sleep 0.1; done
